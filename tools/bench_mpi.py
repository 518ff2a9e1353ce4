"""tools/bench --mpi: one input decimated over 2 and 4 MPI ranks, against one process (issue 19).

For every size, N points sampled on the Stanford bunny (seed 7, as tools/bench --decimate),
one after another:

  one process   build/crust -q reconstruct IN OUT.drc --report R.json --no-inspect
                --set grid.memory_budget=BUDGET -t 2
  K ranks       mpirun -n K --oversubscribe --bind-to none build/crust ... the same, -t 2 on
                every rank (without --bind-to none, mpirun binds each of 2 ranks to one core):
                rank 0 runs every stage but the decimation alone, the others sleep until
                it calls them in; in the decimation K x 2 workers share the 2 cores

Prints one markdown row per run: the wall time of the command, the grid, outliers, decimate
and replay stages' seconds, every rank's seconds in each, peak private memory over it and bytes sent to
other ranks (the report's rankN_* counts), the splits the replay's parts left to the borders
(decimate.replay_on_ranks: the replay streams in one part per rank), the write stage's
seconds and, under mpirun, every rank's tiles encoded and seconds encoding them
(rankN_tiles, rankN_encode_seconds), rank 0's peak private memory over the whole run, the
output's vertices (every input point one) and whether the output is the single process's
byte for byte (not with the replay over the ranks: its triangles differ near the parts'
borders).
"""
import hashlib
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crustlib  # noqa: E402
from crustlib import BUILD, CRUST  # noqa: E402

RANKS = (0, 2, 4)  # 0: one process without mpirun (under mpirun -n 1 every collective is local: the same run)
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}


def digest(path):
    """Of a file, or of every file of a tileset directory (names and bytes, in sorted order)."""
    h = hashlib.sha256()
    files = [path] if os.path.isfile(path) else sorted(
        os.path.join(d, f) for d, _, names in os.walk(path) for f in names)
    for name in files:
        h.update(os.path.relpath(name, path).encode())
        with open(name, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()


def run_crust(path, out, ranks, budget, settings=()):
    """crust reconstruct PATH OUT with 2 threads (under mpirun -n RANKS when RANKS > 0, without
    core binding: threads per rank), `settings` as --set: the wall time and the report."""
    report = out + ".json"
    cmd = [CRUST, "-q", "reconstruct", path, out, "--report", report, "--no-inspect",
           "--set", f"grid.memory_budget={budget}", "-t", "2"]
    for setting in settings:
        cmd += ["--set", setting]
    if ranks > 0:
        cmd = ["mpirun", "-n", str(ranks), "--bind-to", "none"] + cmd
    start = time.monotonic()
    subprocess.run(cmd, check=True, env={**os.environ, **MPI_ENV})
    wall = time.monotonic() - start
    with open(report) as f:
        return wall, json.load(f)


def bunny(n):
    """N points sampled on the Stanford bunny (seed 7), made once."""
    return crustlib.sample(crustlib.shared_file("stanford_bunny/bun_zipper.ply"),
                           os.path.join(BUILD, "bench", f"bun_zipper_{n}.ply"), n, 7)


def per_rank(stage, key):
    """Every rank's `key` of a stage over the ranks (seconds, or bytes in MiB); - without ranks."""
    if "ranks" not in stage:
        return "-"
    return " / ".join((f"{stage[f'rank{i}_{key}']:.1f}" if key.endswith("seconds") else mib(stage[f"rank{i}_{key}"]))
                      for i in range(int(stage["ranks"])))


def one_run(path, n, ranks, budget):
    out = os.path.join(BUILD, "bench", f"mpi_{n}_{ranks}.drc")  # a tileset beyond the budget
    wall, r = run_crust(path, out, ranks, budget)
    tileset = os.path.splitext(out)[0]
    out = tileset if os.path.isdir(tileset) else out
    stage = next(s for s in r["stages"] if s["name"] == "decimate")
    write = next(s for s in r["stages"] if s["name"] == "write")
    return wall, stage, write, r, digest(out), 2


def rank0_replay(report):
    """Rank 0's seconds in the replay over the ranks: sending the shares, the parts' remainders
    back, gathering and concatenating the parts (after the exact positions since 12-24: in
    the input_positions stage; 0 when the ranks write the output), the border replay."""
    st = {s["name"]: s for s in report["stages"]}
    replay = st["replay"]
    if "ranks" not in replay:
        return "-"
    later = {**replay, **st.get("input_positions", {})}
    gather = later.get("gather_seconds", 0) + replay.get("remainders_seconds", 0)
    return " / ".join(f"{v:.1f}" for v in (replay["share_seconds"], gather, later.get("concatenate_seconds", 0),
                                             replay["border_seconds"]))


def mib(b):
    return f"{b / 2**20:,.0f}"


def mpi_table(sizes, budget):
    rows = ["| points | ranks | threads per rank | end to end (s) | grid (s) | per rank: grid s | "
            "per rank: peak private MiB in it | per rank: MiB sent | outliers (s) | per rank: its bounds s | decimate (s) | per rank: decimation s | "
            "per rank: peak private MiB in it | per rank: MiB sent | replay (s) | per rank: its part s | "
            "rank 0: shares, gather, concatenation, border s | "
            "per rank: peak private MiB in it | per rank: MiB sent | splits left to the borders | write (s) | "
            "per rank: tiles, encoding s | rank 0 peak private MiB | vertices | same bytes as one process |",
            "|---:|---:|---:|---:|---:|---|---|---|---:|---|---:|---|---|---|---:|---|---|---|---|---:|---:|---|---:|---:|---|"]
    for n in sizes:
        path = bunny(n)
        reference = None
        for ranks in RANKS:
            wall, stage, write, report, sha, threads = one_run(path, n, ranks, budget)
            replay = next(s for s in report["stages"] if s["name"] == "replay")
            grid = next(s for s in report["stages"] if s["name"] == "grid")
            outliers = next(s for s in report["stages"] if s["name"] == "outliers")
            reference = reference or sha

            rank0 = rank0_replay(report)
            tiles = " / ".join(f"{write[f'rank{i}_tiles']:.0f}, {write[f'rank{i}_encode_seconds']:.1f}"
                               for i in range(int(write["ranks"]))) if "ranks" in write else "-"
            rows.append(f"| {n:,} | {ranks if ranks else '1 (no mpirun)'} | {threads} | {wall:.1f} | "
                        f"{grid['seconds']:.1f} | {per_rank(grid, 'seconds')} | {per_rank(grid, 'peak_private_bytes')} | "
                        f"{per_rank(grid, 'bytes_sent')} | {outliers['seconds']:.1f} | {per_rank(outliers, 'seconds')} | "
                        f"{stage['seconds']:.1f} | {per_rank(stage, 'seconds')} | {per_rank(stage, 'peak_private_bytes')} | "
                        f"{per_rank(stage, 'bytes_sent')} | {replay['seconds']:.1f} | {per_rank(replay, 'part_seconds')} | {rank0} | "
                        f"{per_rank(replay, 'peak_private_bytes')} | {per_rank(replay, 'bytes_sent')} | "
                        f"{replay.get('deferred_splits', 0):,.0f} | {write['seconds']:.1f} | {tiles} | "
                        f"{mib(report['peak_private_bytes'])} | {write['vertices']:,.0f} | "
                        f"{'yes' if sha == reference else 'no'} |")
            print(rows[-1], file=sys.stderr)
            sys.stderr.flush()
    return "\n".join(rows)


def ply_run(path, n, ranks, budget, on_ranks):
    """One run writing a .ply: under mpirun with output.write_on_ranks = on_ranks."""
    out = os.path.join(BUILD, "bench", f"mpi_{n}_{ranks}_{'ranks' if on_ranks else 'root'}.ply")
    wall, r = run_crust(path, out, ranks, budget, [f"output.write_on_ranks={str(on_ranks).lower()}"])
    sha = digest(out)
    os.remove(out)  # gigabytes each
    return wall, r, sha


def ply_table(sizes, budget):
    """tools/bench --mpi-ply: the .ply output written by every rank (output.write_on_ranks, the
    default) against the parts gathered on rank 0 (false), on 2 and 4 ranks, and one process."""
    rows = ["| points | ranks | .ply written by | end to end (s) | replay (s) | rank 0: shares, gather, concatenation, "
            "border s | input positions (s) | per rank: its positions s | per rank: MiB sent in it | write (s) | "
            "per rank: write s | per rank: MiB of records | per rank: MiB sent in it | rank 0 peak private MiB | "
            "rank 0 work directory peak MiB | vertices | same bytes as rank 0 writing |",
            "|---:|---:|---|---:|---:|---|---:|---|---|---:|---|---|---|---:|---:|---:|---|"]
    for n in sizes:
        path = bunny(n)
        for ranks in RANKS:
            gathered = None
            for on_ranks in ((False, True) if ranks else (True,)):
                wall, r, sha = ply_run(path, n, ranks, budget, on_ranks)
                gathered = gathered or sha
                st = {s["name"]: s for s in r["stages"]}
                replay, positions, write = st["replay"], st["input_positions"], st["write"]
                rank0 = rank0_replay(r)
                by = "one process" if not ranks else ("every rank" if write.get("written_by_ranks") else "rank 0")
                rows.append(f"| {n:,} | {ranks if ranks else 1} | {by} | {wall:.1f} | {replay['seconds']:.1f} | {rank0} | "
                            f"{positions['seconds']:.1f} | {per_rank(positions, 'seconds')} | {per_rank(positions, 'bytes_sent')} | "
                            f"{write['seconds']:.1f} | {per_rank(write, 'seconds')} | {per_rank(write, 'bytes')} | "
                            f"{per_rank(write, 'bytes_sent')} | {mib(r['peak_private_bytes'])} | "
                            f"{mib(r['workdir_peak_bytes'])} | {write['vertices']:,.0f} | "
                            f"{('yes' if sha == gathered else 'no') if ranks else '-'} |")
                print(rows[-1], file=sys.stderr)
                sys.stderr.flush()
    return "\n".join(rows)
