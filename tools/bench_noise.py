"""The table of issue 37: the defaults on families of inputs, not on files (tools/bench --noise).

  clean: the vertices of meshes, of the same meshes decimated by CGAL's edge collapse to 50%,
         20%, 10%, 5% and 2% of their edges (compare_simplify), and random samples of them:
         no point may move (used input fraction 1.0, no denoise stage);
  noisy: 200k samples with Gaussian noise of 0.05%, 0.1%, 0.25% and 0.5% of the diagonal,
         with and without 1% outliers: F@0.5% against the true surface, loops, components;
  raw:   the merged range scans, frames and lidar of ../shared/data (F against their points).
"""
import json
import os
import subprocess
import sys

import crustlib
from crustlib import BUILD, cgal_file, shared_file

BENCH = os.path.join(BUILD, "bench", "noise")


def meshes():
    """(name, mesh file) of every mesh of the families that is on this machine."""
    found = [("bunny", shared_file("stanford_bunny/bun_zipper.ply")),
             ("dragon res3", shared_file("stanford_dragon/dragon_vrip_res3.ply")),
             ("owl (photogrammetry)", shared_file("photogrammetry/owl_decimated.ply")),
             ("bird bath (photogrammetry)", shared_file("photogrammetry/birdBath_decimated.ply"))]
    for rel in ("armadillo", "ChineseDragon-10kv", "lion-head", "camel", "mannequin-devil", "elephant"):
        found.append((rel, cgal_file(f"data/meshes/{rel}.off")))
    return [(n, p) for n, p in found if p]


def vertices_of(mesh, name):
    """The vertices its faces use, as a point file (shortest round-trip digits: exact)."""
    out = os.path.join(BENCH, name + ".xyz")
    if not os.path.exists(out):
        import numpy as np
        v, f = crustlib.meshio().read_geometry(mesh)[:2]
        with open(out + ".tmp", "w") as fh:
            for p in np.asarray(v)[np.unique(np.asarray(f).ravel())]:
                fh.write(" ".join(repr(float(c)) for c in p) + "\n")
        os.replace(out + ".tmp", out)
    return out


def decimated(mesh, name, ratio):
    """The mesh decimated by CGAL's edge collapse, or None when that fails or takes more than
    two minutes (the dragon's 10%: its open borders)."""
    out = os.path.join(BENCH, f"{name}_dec{ratio}.ply")
    failed = out + ".failed"  # once is enough: the next run skips it at once
    if os.path.exists(failed):
        return None
    if not os.path.exists(out):
        try:
            subprocess.run([os.path.join(BUILD, "compare_simplify"), mesh, out, str(ratio)], check=True,
                           stdout=subprocess.DEVNULL, timeout=120)
        except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as e:
            print(f"{name} decimated to {ratio}: {e}", file=sys.stderr)
            open(failed, "w").close()
            return None
    return out


def run_defaults(path):
    """crust reconstruct with the defaults: the report and the output."""
    out, report = os.path.join(BENCH, "out.ply"), os.path.join(BENCH, "out.json")
    subprocess.run([os.path.join(BUILD, "crust"), "-q", "reconstruct", path, out, "--report", report, "--no-inspect"],
                   check=True)
    with open(report) as f:
        return out, json.load(f)


def row(family, name, path, ref, fkey, points=None):
    out, r = run_defaults(path)
    st = {x["name"]: x for x in r["stages"]}
    total = sum(x["seconds"] for x in r["stages"])
    a = st.get("analyse", {})
    q = crustlib.inspect(out, ref, points=points)
    moved = r.get("points_moved", 0)
    line = (f"| {family} | {name} | {int(st['grid']['points']):,} | {int(a.get('noisy_regions', 0))} / "
            f"{int(a.get('regions', 0))} | {int(moved):,} | "
            f"{format(q['used_input_fraction'], '.4f') if points else '-'} | "
            f"{q['distances'][fkey]:.4f} | {q['boundary_loops']} | {q['components']} | {q['non_manifold_edges']} | "
            f"{100 * a.get('seconds', 0) / total:.1f}% |")
    print(line, file=sys.stderr)
    return line, (family, q, moved, fkey)


def families_table():
    os.makedirs(BENCH, exist_ok=True)
    crustlib.build("crust", "compare_simplify")
    lines = ["| family | input | points | noisy regions | points moved | used input fraction | F | boundary loops | "
             "components | non-manifold edges | analyse share |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    results = []
    for name, mesh in meshes():
        key = name.split()[0]
        inputs = [("vertices", vertices_of(mesh, key))]
        for ratio in (0.5, 0.2, 0.1, 0.05, 0.02):
            dec = decimated(mesh, key, ratio)
            if dec:
                inputs.append((f"decimated to {ratio:.0%}", vertices_of(dec, f"{key}_dec{ratio}")))
        for n in (20000, 200000):
            inputs.append((f"{n // 1000}k random samples", crustlib.sample(mesh, os.path.join(BENCH, f"{key}_{n}.ply"), n, 3)))
        for label, path in inputs:
            line, res = row("clean", f"{name}: {label}", path, mesh, "f_score@0.5%", points=path)
            lines.append(line), results.append(res)
        for noise in ("0.0005", "0.001", "0.0025", "0.005"):
            for outliers in (None, "0.01"):
                path = crustlib.sample(mesh, os.path.join(BENCH, f"{key}_noise{noise}_{outliers or 0}.ply"), 200000, 5,
                                       noise=noise, outliers=outliers)
                label = f"noise {float(noise) * 100:g}%" + (", 1% outliers" if outliers else "")
                line, res = row("noisy", f"{name}: {label}", path, mesh, "f_score@0.5%")
                lines.append(line), results.append(res)
    for rel, fkey in (("stanford_bunny/bunny_scans_merged.xyz", "f_score@1%"),
                      ("stanford_dragon/dragon_stand_merged.xyz", "f_score@1%"),
                      ("single_view/table_scene_mug_stereo_textured.ply", "f_score@0.5%"),
                      ("single_view/kinect_frame_20121214T142255.ply", "f_score@0.5%"),
                      ("single_view/room_scan1.ply", "f_score@0.5%"),
                      ("lidar/autzen_trim.xyz", "f_score@0.5%"), ("lidar/warsaw_small.xyz", "f_score@0.5%")):
        path = shared_file(rel)
        if path:
            line, res = row("raw", os.path.basename(rel), path, path, fkey, points=path)
            lines.append(line), results.append(res)
    return "\n".join(lines + ["", summary(results), ""])


def summary(results):
    """The issue's targets, family by family: how many rows meet them."""
    clean = [(q, m) for f, q, m, _ in results if f == "clean"]
    noisy = [(q, k) for f, q, _, k in results if f == "noisy"]
    ok_clean = sum(1 for q, m in clean if m == 0 and q.get("used_input_fraction", 0) >= 0.999)
    ok_noisy = sum(1 for q, k in noisy if q["distances"][k] >= 0.99)
    return (f"clean rows with no point moved (used input fraction >= 0.999): {ok_clean} of {len(clean)}; "
            f"noisy rows with F@0.5% >= 0.99: {ok_noisy} of {len(noisy)}")
