// Every key of the job, declared once, section by section (the order of `crust config
// --defaults` and of configs/default.toml).
#include "pipeline/config_keys.hpp"

namespace crust::detail {
namespace {

// The job and the run.
std::vector<KeyDecl> job_keys() {
  return {
      string_list_key("inputs", [](Config& c) -> std::vector<std::string>& { return c.job.inputs; },
                      "job: point files to reconstruct, relative to the job file"),
      string_key("log", [](Config& c) -> std::string& { return c.job.log; },
                 "job: also append the log to this file (relative to the job file); empty for none"),
      string_key("output.path", [](Config& c) -> std::string& { return c.job.output; },
                 "job: output file pattern ({stem} = input file name without extension) or a directory; "
                 "a top-level `output = \"...\"` means the same"),
      string_key("report", [](Config& c) -> std::string& { return c.job.report; },
                 "job: JSON report file pattern ({stem} as in output); empty for none"),
      string_key("html", [](Config& c) -> std::string& { return c.job.html; },
                 "job: the HTML report of the run (relative to the job file), with crust-run.json beside it; "
                 "empty = report.html in the directory of the first output; \"none\" for no page"),
      int_key("run.threads", [](Config& c) -> int& { return c.run.threads; }, 0, 1024,
              "worker threads; 0 = all hardware threads"),
      string_key("run.workdir", [](Config& c) -> std::string& { return c.run.workdir; },
                 "work directory for the grid and other temporary files; empty = <output stem>.crust-work "
                 "beside the output (a job with several inputs uses one subdirectory per input)"),
      bool_key("run.keep_workdir", [](Config& c) -> bool& { return c.run.keep_workdir; },
               "keep the work directory after the run (it is removed otherwise, also when the run fails)"),
      bool_key("run.resume", [](Config& c) -> bool& { return c.run.resume; },
               "take the steps a killed run completed (grid, outliers, denoise, decimate, reconstruct, a streamed "
               "replay, a streamed tileset's tiles) from its work directory when their manifests match, and "
               "continue a killed decimation after its last complete iteration, a streamed replay after its last "
               "complete region, a tileset after its last batch of tiles; crust run resumes by default "
               "(--restart: not)"),
      string_key("run.debug_stop_after", [](Config& c) -> std::string& { return c.run.debug_stop_after; },
                 "test hook: the process kills itself (SIGKILL) once this step (grid, outliers, denoise, "
                 "decimate, reconstruct, replay, tiles) is complete, or at a checkpoint: decimate-level-N (the "
                 "decimation's iteration N), replay-region-N (the streamed replay's region N), tiles-batch-N "
                 "(a tileset's batch N of tiles); empty for none"),
      int_key("run.debug_replay_parts", [](Config& c) -> int& { return c.run.debug_replay_parts; }, 0, 4096,
              "test hook: one process replays streamed in this many parts one after another, as under mpirun as "
              "many ranks do at once (decimate.replay_on_ranks), so that the two can be compared; 0 or 1: not"),
  };
}

// The grid (7.1).
std::vector<KeyDecl> grid_keys() {
  return {
      real_key("grid.density", [](Config& c) -> double& { return c.grid.density; }, 0.01, 1000.0,
               "3D grid cell size = longest bounding-box side / (cbrt(N) / density) (7.1)"),
      int_key("grid.points_per_cell", [](Config& c) -> std::size_t& { return c.grid.points_per_cell; }, 0,
              1000000000, "the cell size for about this many points per non-empty cell, measured by counting passes "
              "(more when the cells would take over an eighth of grid.memory_budget); 0 = the thesis's rule "
              "(grid.density), whose cells hold N^(1/3) points on a surface"),
      int_key("grid.sample_above", [](Config& c) -> std::uint64_t& { return c.grid.sample_above; }, 0,
              std::int64_t{1} << 40, "inputs of more points measure the occupancy of grid.points_per_cell's candidate "
              "cell sizes on a quarter of the points (picked by a hash of the file index), then count every point "
              "once at the size found"),
      size_key("grid.memory_budget", [](Config& c) -> std::uint64_t& { return c.grid.memory_budget; },
               "bound on private (anonymous) memory for buffers, the cell directory and per-brick working "
               "sets, e.g. \"2GiB\"; \"auto\" = half of the physical memory (mapped file pages not counted)"),
  };
}

// Preprocessing (7.2): order, outliers, denoising.
std::vector<KeyDecl> preprocess_keys() {
  return {
      string_list_key("preprocess.order", [](Config& c) -> std::vector<std::string>& { return c.preprocess.order; },
                      "the preprocessing steps in their order: \"outliers\", \"denoise\" (the thesis notes they may be "
                      "swapped); a step runs when its method is not \"none\""),
      enum_key<OutlierMethod>("outliers.method", [](Config& c) -> OutlierMethod& { return c.outliers.method; },
               {{"auto", OutlierMethod::automatic}, {"none", OutlierMethod::none},
                {"statistical", OutlierMethod::statistical}, {"radius", OutlierMethod::radius},
                {"local", OutlierMethod::local}},
               "outlier removal: auto (= local: removes only points far from the points around them; clean input "
               "keeps every point), statistical (mean distance to the k nearest neighbours against the global mean), "
               "radius (few neighbours within a radius), local (that distance against the neighbours' own), or none"),
      int_key("outliers.k", [](Config& c) -> std::size_t& { return c.outliers.k; }, 1, 1000,
              "statistical: neighbours of the mean distance"),
      real_key("outliers.std_ratio", [](Config& c) -> double& { return c.outliers.std_ratio; }, 0.0, 100.0,
               "statistical: a point is an outlier above the mean + std_ratio standard deviations (of the inliers: sigma clipping)"),
      real_key("outliers.radius", [](Config& c) -> double& { return c.outliers.radius; }, 0.0, 1e12,
               "radius: the search radius; 0 = 4 x the mean nearest-neighbour distance"),
      int_key("outliers.min_neighbours", [](Config& c) -> std::size_t& { return c.outliers.min_neighbours; }, 1, 1000,
              "radius: a point with fewer neighbours within the radius is an outlier"),
      real_key("outliers.local_ratio", [](Config& c) -> double& { return c.outliers.local_ratio; }, 1.0, 1e6,
               "local, auto: a point is an outlier when its mean distance to its k nearest neighbours is more than "
               "this many times the median of theirs (stray points score 50-100, clean vertices at most about 11)"),
      enum_key<DenoiseMethod>("denoise.method", [](Config& c) -> DenoiseMethod& { return c.denoise.method; },
               {{"auto", DenoiseMethod::automatic}, {"none", DenoiseMethod::none}, {"laplace", DenoiseMethod::laplace},
                {"normal", DenoiseMethod::normal}, {"jet", DenoiseMethod::jet}},
               "point denoising: auto (measure the noise on a sample, region by region; clean regions are left as "
               "they are, noisy ones are jet-denoised until their residual is below denoise.target_residual), laplace (7.2.1), normal (7.2.2, "
               "onto the PCA plane of the neighbours), jet (onto the quadric fitted to the neighbours), or none"),
      int_key("denoise.k", [](Config& c) -> std::size_t& { return c.denoise.k; }, 3, 1000,
              "nearest neighbours of the denoising"),
      int_key("denoise.iterations", [](Config& c) -> int& { return c.denoise.iterations; }, 0, 100,
              "denoising iterations; 0 = the method's default (laplace 1, normal 2, jet 2, auto at most 4); more "
              "Laplace iterations cluster the points (a warning says so)"),
      real_key("denoise.noisy_residual", [](Config& c) -> double& { return c.denoise.noisy_residual; }, 0.0, 10.0,
               "auto: a region can be noisy only when the median residual of local quadric fits, relative to the "
               "point spacing, is above this (clean scans and meshes' vertices: 0.01-0.14, raw merged range scans "
               "and noisy samples 0.11-0.38), and then only when its deviations behave as noise (the next two)"),
      real_key("denoise.noise_plane_fraction", [](Config& c) -> double& { return c.denoise.noise_plane_fraction; }, 0.0,
               2.0,
               "auto: noise when the quadric keeps at least this fraction of what pure noise keeps of a plane's "
               "residual (0.91 for k = 20; clean vertices and samples 0.24-0.72 of the plane's, noisy 0.86-0.95): "
               "detail and curvature are what a quadric follows"),
      real_key("denoise.noise_scale_factor", [](Config& c) -> double& { return c.denoise.noise_scale_factor; }, 0.0,
               10.0,
               "auto: noise when the quadric's residual over 2k neighbours is at most this many times pure noise's "
               "growth over k (1.09 for k = 20; clean 1.38-2.28, noisy 1.09-1.26): detail grows with the "
               "neighbourhood, noise does not"),
      int_key("denoise.min_points", [](Config& c) -> std::size_t& { return c.denoise.min_points; }, 0,
              std::int64_t{1} << 40,
              "auto: below this many points nothing is denoised (a shape sampled too sparsely for its detail is "
              "noise to every neighbourhood statistic; sensor scans have far more points)"),
      real_key("denoise.target_residual", [](Config& c) -> double& { return c.denoise.target_residual; }, 0.0, 10.0,
               "auto: denoise until the median residual is below this; points whose own residual is below it stay"),
      bool_key("denoise.translate_back", [](Config& c) -> bool& { return c.denoise.translate_back; },
               "after reconstruction and repair, move every vertex back to its input point (7.2.2), so the mesh "
               "interpolates the raw scan"),
  };
}

// Decimation (7.3) and the replay.
std::vector<KeyDecl> decimate_keys() {
  return {
      bool_key("decimate.enabled", [](Config& c) -> bool& { return c.decimate.enabled; },
               "decimate (7.3) when the input has more points than decimate.target_points, or than the memory "
               "budget allows for the Delaunay/CRUST stages when that is 0"),
      int_key("decimate.target_points", [](Config& c) -> std::size_t& { return c.decimate.target_points; }, 0,
              std::int64_t{1} << 40, "decimate until at most this many points remain; 0 = what grid.memory_budget allows"),
      bool_key("decimate.replay", [](Config& c) -> bool& { return c.decimate.replay; },
               "replay the merge graph backwards after the reconstruction, putting every original point back into "
               "the mesh (12.1); false stops at the reduced reconstruction (a preview)"),
      enum_key<DecimateParams::Streaming>(
          "decimate.stream_replay", [](Config& c) -> DecimateParams::Streaming& { return c.decimate.stream_replay; },
          {{"auto", DecimateParams::Streaming::automatic},
           {"on", DecimateParams::Streaming::always},
           {"off", DecimateParams::Streaming::never}},
          "replay region by region, streaming the finished mesh to disk so that it never is in memory as a whole "
          "(.ply and .drc outputs, the latter as a tileset): auto = when the whole mesh would not fit "
          "grid.memory_budget; on; off (in memory, in parallel)"),
      bool_key("decimate.replay_on_ranks", [](Config& c) -> bool& { return c.decimate.replay_on_ranks; },
               "under mpirun with several ranks: replay in parts, one per rank at once, streamed, the parts' "
               "borders finished on rank 0 (the same vertices and topology as one process, triangles differing near "
               "the borders); false: rank 0 replays alone, as one process (decimate.stream_replay = off wins)"),
      int_key("decimate.max_iterations", [](Config& c) -> int& { return c.decimate.max_iterations; }, 1, 1000,
              "decimation iterations at most"),
  };
}

// The CRUST stages (chapter 8).
std::vector<KeyDecl> crust_keys() {
  return {
      enum_key<DelaunayMode>("crust.delaunay",
               [](Config& c) -> DelaunayMode& { return c.crust.delaunay; },
               {{"auto", DelaunayMode::automatic}, {"sequential", DelaunayMode::sequential},
                {"parallel", DelaunayMode::parallel}},
               "Delaunay build: auto (parallel from 4 threads on), sequential, or parallel (TBB, lock grid)"),
      enum_key<NormalMethod>("crust.normals",
               [](Config& c) -> NormalMethod& { return c.crust.normals; },
               {{"average", NormalMethod::average}, {"pole", NormalMethod::pole}},
               "normal estimate: average of Voronoi vertices in the pole's half-space (8.4) or the pole vector (8.3)"),
      real_key("crust.theta_deg", [](Config& c) -> double& { return c.crust.theta_deg; }, 0.0, 90.0,
               "Voronoi filtering angle theta in degrees (4.4)"),
      bool_key("crust.prefilter", [](Config& c) -> bool& { return c.crust.prefilter; },
               "tetrahedra prefiltering: a tet with 3 or 4 marked faces keeps the 2 most coplanar (8.7)"),
      enum_key<ExtractionRule>("crust.extraction_rule",
               [](Config& c) -> ExtractionRule& { return c.crust.extraction_rule; },
               {{"shortest_edge", ExtractionRule::shortest_edge},
                {"smallest_angle", ExtractionRule::smallest_angle},
                {"first_tetrahedron", ExtractionRule::first_tetrahedron}},
               "manifold extraction: choice among several triangles on one edge (8.6)"),
      real_key("crust.max_normal_angle_deg",
               [](Config& c) -> double& { return c.crust.max_normal_angle_deg; }, 1.0, 180.0,
               "manifold extraction never joins two triangles whose normals differ by more (degrees)"),
      bool_key("crust.orient_outward", [](Config& c) -> bool& { return c.crust.orient_outward; },
               "orient every closed component so that its normals point outwards"),
  };
}

// The mesh repair (chapter 9).
std::vector<KeyDecl> repair_keys() {
  return {
      bool_key("repair.fan_filter", [](Config& c) -> bool& { return c.repair.fan_filter; },
               "triangle-fan filtering, then filling of the triangle holes it leaves (9.1)"),
      bool_key("repair.boundary_filter", [](Config& c) -> bool& { return c.repair.boundary_filter; },
               "adaptive boundary filtering (9.2)"),
      bool_key("repair.fill_holes", [](Config& c) -> bool& { return c.repair.fill_holes; },
               "hole tracing and ear-cut filling (9.3)"),
      real_key("repair.boundary_c_be", [](Config& c) -> double& { return c.repair.boundary_c_be; }, 0.0, 1000.0,
               "boundary filter: edge factor for triangles across the surface, m = c_be + c_se |n_p . n_t| (9.2)"),
      real_key("repair.boundary_c_se", [](Config& c) -> double& { return c.repair.boundary_c_se; }, 0.0, 1000.0,
               "boundary filter: extra edge factor for triangles along the surface (9.2)"),
      int_key("repair.max_hole_edges", [](Config& c) -> int& { return c.repair.max_hole_edges; }, 3, 100000,
              "holes with up to this many edges are filled; larger ones are boundaries (9.3)"),
      real_key("repair.max_hole_fraction", [](Config& c) -> double& { return c.repair.max_hole_fraction; }, 0.0, 10.0,
               "holes of up to this times the square root of their component's triangle count are sampling gaps and "
               "filled too (when more than repair.max_hole_edges), e.g. 0.15: gaps of 50-150 edges in closed scans of "
               "10^5-10^6 triangles, while rims of open scans (1.6-2.8 square roots) stay open; 0 = off (the default: "
               "it also closes real openings such as a scanned statue's unseen base)"),
      real_key("repair.max_gap_fraction", [](Config& c) -> double& { return c.repair.max_gap_fraction; }, 0.0, 10.0,
               "loops beyond repair.max_hole_edges and up to this times the square root of their component's triangle "
               "count are sampling-gap candidates: closed when the points support the patch (repair.gap_support); "
               "0 = off"),
      real_key("repair.gap_support", [](Config& c) -> double& { return c.repair.gap_support; }, 0.1, 100.0,
               "a sampling gap's patch is kept when the centre and edge midpoints of every new triangle are within this "
               "many local edge lengths of a point (of the points reconstructed, used or not); 4: a round gap up to 8 "
               "edges across closes without points under it (its perimeter, about 25 edges, half the thesis's 50), a "
               "wider one only over points"),
      int_key("repair.stray_component_vertices",
              [](Config& c) -> int& { return c.repair.stray_component_vertices; }, 0, 1000000,
              "components with fewer vertices, in a mesh with one at least 10 times larger, are stray clusters and "
              "removed (their points are counted as stray in the report); 0 keeps every component"),
      enum_key<EarEvaluation>("repair.ear_evaluation",
               [](Config& c) -> EarEvaluation& { return c.repair.ear_evaluation; },
               {{"neighbour_angle", EarEvaluation::neighbour_angle}, {"angle", EarEvaluation::angle},
                {"edge_length", EarEvaluation::edge_length}},
               "ear choice when filling holes: neighbours' angle product, smallest angle, shortest new edge (9.3)"),
  };
}

// The output formats.
std::vector<KeyDecl> output_keys() {
  return {
      int_key("output.draco_position_bits", [](Config& c) -> int& { return c.output.draco_position_bits; }, 1, 30,
              "Draco (.drc) output: position quantization bits per coordinate"),
      int_key("output.draco_compression_level", [](Config& c) -> int& { return c.output.draco_compression_level; },
              0, 10, "Draco (.drc) output: compression level, 0 fastest to 10 smallest"),
      bool_key("output.draco_normals", [](Config& c) -> bool& { return c.output.draco_normals; },
               "Draco (.drc) output: also store vertex normals"),
      bool_key("output.input_index", [](Config& c) -> bool& { return c.output.input_index; },
               ".ply output: a vertex property input_index with the file index of each vertex's input point"),
      bool_key("output.tiles", [](Config& c) -> bool& { return c.output.tiles; },
               ".drc output: write a 3D Tiles 1.1 tileset instead (the directory named after the output without its "
               "extension: tileset.json, tiles/NNNN.glb with KHR_draco_mesh_compression and tiles/NNNN.drc); also "
               "done when encoding one .drc would not fit grid.memory_budget"),
      int_key("output.tile_max_faces", [](Config& c) -> std::size_t& { return c.output.tile_max_faces; }, 1,
              1000000000, "tiled output: triangles per tile at most (tiles are spatial regions)"),
      bool_key("output.write_on_ranks", [](Config& c) -> bool& { return c.output.write_on_ranks; },
               ".ply output under mpirun with the replay over the ranks (decimate.replay_on_ranks): every rank "
               "writes its own part of the file at its place (MPI-IO); when a rank does not see the output "
               "directory, rank 0 writes all of it from pieces the ranks send; false: the parts come to rank 0, "
               "which writes the file"),
  };
}

}  // namespace

const std::vector<KeyDecl>& declarations() {
  static const std::vector<KeyDecl> keys = [] {
    std::vector<KeyDecl> all;
    for (auto section : {job_keys, grid_keys, preprocess_keys, decimate_keys, crust_keys, repair_keys, output_keys}) {
      std::vector<KeyDecl> part = section();
      all.insert(all.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
    }
    return all;
  }();
  return keys;
}

}  // namespace crust::detail
