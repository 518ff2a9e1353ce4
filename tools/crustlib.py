"""Shared by tools/bench, tools/compare/run and tools/checksums: paths, the build prelude,
the input data (CGAL's example data, ../shared/data, sampled clouds) and reading crust's
outputs (`crust inspect --json`, the JSON report, the stage list).

Import with `sys.path.insert(0, <the tools folder>)`, then `import crustlib`.
"""
import json
import os
import subprocess
import sys

TOOLS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TOOLS)
BUILD = os.path.join(ROOT, "build")
CRUST = os.path.join(BUILD, "crust")
SHARED = os.path.join(ROOT, "..", "shared")
MKCLOUD = os.path.join(SHARED, "tools", "mkcloud.py")
PYTHON = "/usr/bin/python3"  # the one with numpy and scipy (../shared/tools)


def run(cmd, **kw):
    """subprocess.run that raises on a non-zero exit."""
    return subprocess.run(cmd, check=True, **kw)


def build(*targets):
    """The build prelude: tools/build (set-up on a fresh machine, then ninja) for `targets`."""
    run([os.path.join(TOOLS, "build"), *targets], stdout=subprocess.DEVNULL)


def cgal_file(rel):
    """A file of CGAL's example data (libcgal-demo), extracted by tools/data into build/data."""
    return run([os.path.join(TOOLS, "data"), rel], capture_output=True, text=True).stdout.strip()


def gunzip(gz, out):
    """`gz` decompressed to `out` once (atomically); None when neither exists."""
    if not os.path.exists(out) and os.path.exists(gz):
        os.makedirs(os.path.dirname(out), exist_ok=True)
        with open(out + ".tmp", "wb") as f:
            run(["gzip", "-dc", gz], stdout=f)
        os.replace(out + ".tmp", out)
    return out if os.path.exists(out) else None


def shared_file(rel, into=os.path.join(BUILD, "bench")):
    """../shared/data/REL (or REL.gz, decompressed once into `into`); None when absent."""
    src = os.path.join(SHARED, "data", rel)
    if os.path.exists(src + ".gz"):
        return gunzip(src + ".gz", os.path.join(into, os.path.basename(rel)))
    return src if os.path.exists(src) else None


def meshio():
    """../shared/tools/meshio_np (numpy point and mesh I/O)."""
    sys.path.insert(0, os.path.join(SHARED, "tools"))
    import meshio_np
    return meshio_np


def sample(mesh, out, n, seed, noise=None, outliers=None):
    """mkcloud.py: n points on `mesh` (Gaussian noise and outliers as fractions of the
    diagonal), written once to `out`."""
    if not os.path.exists(out):
        cmd = [PYTHON, MKCLOUD, mesh, out, "--n", str(n), "--seed", str(seed)]
        if noise is not None:
            cmd += ["--noise", str(noise)]
        if outliers is not None:
            cmd += ["--outliers", str(outliers)]
        run(cmd, stdout=subprocess.DEVNULL)
    return out


def inspect(mesh, ref=None, points=None, budget=None):
    """`crust inspect MESH [--ref REF] [--points POINTS] [--memory-budget B] --json` as a dict."""
    cmd = [CRUST, "inspect", mesh, "--json"]
    if ref:
        cmd += ["--ref", ref]
    if points:
        cmd += ["--points", points]
    if budget:
        cmd += ["--memory-budget", budget]
    return json.loads(run(cmd, capture_output=True, text=True).stdout)


def read_report(path):
    """crust's JSON report, with `by_stage` (stage name -> its record) added."""
    with open(path) as f:
        report = json.load(f)
    report["by_stage"] = {s["name"]: s for s in report["stages"]}
    return report


def stage_groups():
    """Stage name -> group (front, core, repair, back), from `crust config --stages --json`."""
    out = run([CRUST, "config", "--stages", "--json"], capture_output=True, text=True).stdout
    return {s["name"]: s["group"] for s in json.loads(out)}
