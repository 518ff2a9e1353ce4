"""tools/bench --speed: crust against the bare Delaunay build and Advancing Front (issue 18).

Whole processes on the same file, one after another and alternating (so that drifts of the
machine hit every contender alike), `runs` times each; medians of the wall time and of the
peak RSS (getrusage of the child). The contenders:

  crust 1 thread     crust -q reconstruct IN OUT.ply --set run.threads=1
  crust 2 threads    the same with run.threads=2 (the default on this machine)
  Delaunay           build/compare_delaunay: CGAL's sequential Delaunay_triangulation_3 of the
                     same points (read with crust's readers), nothing else
  Advancing Front    build/compare_afsr: CGAL's Advancing_front_surface_reconstruction
  under contention   crust with 1 and 2 threads while another process keeps one core busy
"""
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from crustlib import BUILD, CRUST  # noqa: E402

BUSY = [sys.executable, "-c", "while True: pass"]


def timed(cmd):
    """Wall seconds and peak RSS bytes of one child process (GNU time's %M)."""
    log = os.path.join(BUILD, "bench", "speed_time.txt")
    start = time.monotonic()
    subprocess.run(["/usr/bin/time", "-f", "%M", "-o", log, *cmd], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seconds = time.monotonic() - start
    with open(log) as f:
        return seconds, int(f.read().split()[-1]) * 1024


def contenders(path):
    out = os.path.join(BUILD, "bench", "speed_out.ply")
    crust = [CRUST, "-q", "reconstruct", path, out]
    return [
        ("crust, run.threads = 1", crust + ["--set", "run.threads=1"], False),
        ("crust, run.threads = 2", crust + ["--set", "run.threads=2"], False),
        ("bare sequential Delaunay (CGAL)", [os.path.join(BUILD, "compare_delaunay"), path, out], False),
        ("CGAL Advancing Front", [os.path.join(BUILD, "compare_afsr"), path, out], False),
        ("crust, run.threads = 1, one core busy", crust + ["--set", "run.threads=1"], True),
        ("crust, run.threads = 2, one core busy", crust + ["--set", "run.threads=2"], True),
    ]


def measure(path, runs):
    """{name: [(seconds, peak bytes)]} over `runs` alternating rounds."""
    results = {}
    for _ in range(runs):
        for name, cmd, busy in contenders(path):
            hog = subprocess.Popen(BUSY) if busy else None
            try:
                results.setdefault(name, []).append(timed(cmd))
            finally:
                if hog:
                    hog.kill()
                    hog.wait()
    return results


def speed_table(name, path, points, runs):
    results = measure(path, runs)
    med = {k: statistics.median(s for s, _ in v) for k, v in results.items()}
    dt = med["bare sequential Delaunay (CGAL)"]
    afsr = med["CGAL Advancing Front"]
    lines = [f"### Speed: {name} ({points:,} points, {runs} alternating runs, medians)", "",
             "| process | wall (s) | / bare Delaunay | / Advancing Front | peak RSS (bytes/point) |",
             "|---|---:|---:|---:|---:|"]
    for k, v in results.items():
        peak = statistics.median(p for _, p in v)
        lines.append(f"| {k} | {med[k]:.2f} | {med[k] / dt:.2f} | {med[k] / afsr:.2f} | "
                     f"{peak / 2**20:.0f} MiB ({peak / points:.0f}) |")
    lines.append("")
    return "\n".join(lines)
