// The in-memory results of resumable steps as work files (checkpoints.hpp).
#include "pipeline/checkpoints.hpp"

#include <cstring>
#include <fstream>
#include <string>

#include "crust/util/error.hpp"

namespace crust::detail {
namespace {

constexpr char kMagic[8] = {'c', 'r', 'u', 's', 't', 'c', 'k', '1'};

class Writer {
 public:
  explicit Writer(const std::filesystem::path& file) : file_(file), out_(file, std::ios::binary | std::ios::trunc) {
    out_.write(kMagic, sizeof kMagic);
  }
  template <class T>
  void value(const T& v) {
    out_.write(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void array(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void finish() {
    out_.flush();
    if (!out_) throw resource_error(file_.string() + ": cannot write the checkpoint");
  }

 private:
  std::filesystem::path file_;
  std::ofstream out_;
};

class Reader {
 public:
  explicit Reader(const std::filesystem::path& file) : file_(file), in_(file, std::ios::binary) {
    char magic[sizeof kMagic] = {};
    in_.read(magic, sizeof magic);
    if (!in_ || std::memcmp(magic, kMagic, sizeof magic) != 0) fail("not a crust checkpoint");
    bytes_left_ = std::filesystem::file_size(file) - sizeof kMagic;
  }
  template <class T>
  void value(T& v) {
    take(sizeof v);
    in_.read(reinterpret_cast<char*>(&v), sizeof v);
  }
  template <class T>
  void array(std::vector<T>& v) {
    std::uint64_t n = 0;
    value(n);
    if (n > bytes_left_ / sizeof(T)) fail("an array longer than the file");
    take(n * sizeof(T));
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  }
  void finish() {
    if (!in_ || bytes_left_ != 0) fail("truncated or with trailing bytes");
  }

 private:
  [[noreturn]] void fail(const std::string& what) { throw input_error(file_.string(), what); }
  void take(std::uint64_t n) {
    if (n > bytes_left_) fail("truncated");
    bytes_left_ -= n;
  }
  std::filesystem::path file_;
  std::ifstream in_;
  std::uint64_t bytes_left_ = 0;
};

}  // namespace

namespace {

// One field list per file, for writing (const) and reading alike.
template <class Archive, class Decimation>
void reduced_points_fields(Archive& a, Decimation& d) {
  a.array(d.reduced.positions);
  a.array(d.reduced.input_index);
  a.value(d.reduced.points_in_file);
  a.value(d.reduced.dropped_nonfinite);
  a.array(d.reduced_nodes);
  a.finish();
}

template <class Archive, class M, class Stray>
void mesh_fields(Archive& a, M& mesh, Stray& stray_points) {
  a.value(mesh.origin);
  a.array(mesh.vertices);
  a.array(mesh.triangles);
  a.array(mesh.vertex_input_index);
  a.array(stray_points);
  a.finish();
}

}  // namespace

void save_reduced_points(const DecimationResult& decimation, const std::filesystem::path& file) {
  Writer w(file);
  reduced_points_fields(w, decimation);
}

void load_reduced_points(DecimationResult& decimation, const std::filesystem::path& file) {
  Reader r(file);
  reduced_points_fields(r, decimation);
}

void save_mesh(const Mesh& mesh, const std::vector<std::uint64_t>& stray_points, const std::filesystem::path& file) {
  Writer w(file);
  mesh_fields(w, mesh, stray_points);
}

void load_mesh(Mesh& mesh, std::vector<std::uint64_t>& stray_points, const std::filesystem::path& file) {
  Reader r(file);
  mesh_fields(r, mesh, stray_points);
}

}  // namespace crust::detail
