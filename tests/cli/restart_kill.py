#!/usr/bin/env python3
"""Bit-identical restart after SIGKILL (issue 14), through the CLI.

  restart_kill.py SPHFDEM SCENE OUT THREADS INTERVAL [--refusals]

1. Runs SCENE to its end without checkpoints: state hash A, series.csv, the XDMF indices.
2. Runs it again with checkpoints every INTERVAL s of simulated time and every 0.05 s of wall
   time: the hash must be A (writing checkpoints never changes the state).
3. Runs it a third time with checkpoints, waits until a complete checkpoint of a step past 60 %
   of the run's steps exists (polling the file names; a .part file is not complete), so that
   the state is well into the run (particles reordered, released, removed; interfaces failed),
   and kills it with SIGKILL. The test fails clearly if the run ended before the kill.
   A half-written row is then appended to the killed run's partial series, as a kill in the
   middle of writing one would leave it.
4. Restarts with --restart: the state hash must be A, series.csv byte for byte the one of 1,
   and every snapshots.xdmf index the one of 1.
With --no-kill, only 1 and 2 (a scene too short to kill mid-run). With --refusals, also: a restart of another scene (another end_time) and a restart of a folder
without checkpoints must exit 2, naming what differs, and leave the folder as it was.
"""
import glob
import json
import os
import signal
import subprocess
import sys
import time


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def run(cmd, expect=0):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != expect:
        fail("%s\nexited %d (expected %d)\nstdout:\n%s\nstderr:\n%s" % (" ".join(cmd), p.returncode, expect, p.stdout, p.stderr))
    return p


def state_hash(out):
    with open(os.path.join(out, "run.json")) as f:
        return json.load(f)["state_hash"]


def read(path):
    with open(path, "rb") as f:
        return f.read()


def xdmf_indices(out):
    return {os.path.relpath(p, out): read(p) for p in sorted(glob.glob(os.path.join(out, "*", "snapshots.xdmf")))}


def maps(out):
    """The run-out maps of a run over a terrain (GeoTIFFs of the maxima), by name."""
    return {os.path.basename(p): read(p) for p in sorted(glob.glob(os.path.join(out, "maps", "*.tif")))}


def main():
    if len(sys.argv) < 6:
        fail(__doc__)
    sphfdem, scene, out, threads, interval = sys.argv[1:6]
    refusals = "--refusals" in sys.argv[6:]
    kill = "--no-kill" not in sys.argv[6:]
    base = [sphfdem, "run", scene, "--quiet", "--threads", threads]
    checkpoints = ["--set", "output.checkpoint_interval=" + interval, "--set", "output.checkpoint_wall_interval=0.2"]
    full, ckpt, killed = (os.path.join(out, d) for d in ("full", "checkpointed", "killed"))
    for d in (full, ckpt, killed):
        subprocess.run(["rm", "-rf", d])

    # 1. The uninterrupted run.
    t0 = time.time()
    run(base + ["--out", full])
    wall = time.time() - t0
    a = state_hash(full)
    with open(os.path.join(full, "run.json")) as f:
        steps = json.load(f)["steps"]
    print("uninterrupted: state hash %s, %d steps (%.2f s)" % (a, steps, wall))

    # 2. The same with checkpoints: the same state.
    run(base + ["--out", ckpt] + checkpoints)
    with open(os.path.join(ckpt, "run.json")) as f:
        written = json.load(f)["checkpoints_written"]
    if written < 2:
        fail("the checkpointed run wrote %d checkpoints; expected several" % written)
    if state_hash(ckpt) != a:
        fail("a run with checkpoints gives state hash %s, without %s" % (state_hash(ckpt), a))
    if read(os.path.join(ckpt, "series.csv")) != read(os.path.join(full, "series.csv")):
        fail("a run with checkpoints writes another series.csv")
    kept = glob.glob(os.path.join(ckpt, "checkpoints", "checkpoint_*.ckpt"))
    if len(kept) != 2:
        fail("%d checkpoints kept after %d written; expected the newest 2" % (len(kept), written))
    print("with checkpoints: the same hash, %d written, 2 kept" % written)
    if not kill:
        print("PASS: checkpoints change nothing (state hash %s, series.csv byte-identical)" % a)
        return

    # 3. Killed after a checkpoint well into the run.
    proc = subprocess.Popen(base + ["--out", killed] + checkpoints, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    pattern = os.path.join(killed, "checkpoints", "checkpoint_*.ckpt")
    target = int(0.6 * steps)
    deadline = time.time() + 60.0 + 10.0 * wall

    def newest_step():
        names = [os.path.basename(p) for p in glob.glob(pattern)]
        return max([int(n[len("checkpoint_"):-len(".ckpt")]) for n in names], default=-1)

    while newest_step() < target:
        if proc.poll() is not None:
            fail("the run ended (exit %s) before writing a checkpoint past step %d that could be killed after; "
                 "make the scene longer or the interval shorter" % (proc.returncode, target))
        if time.time() > deadline:
            proc.kill()
            fail("no checkpoint appeared in %s" % pattern)
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    if proc.returncode != -signal.SIGKILL:
        fail("the run was not killed mid-run: it exited %s first (the scene is too short after its first "
             "checkpoint)" % proc.returncode)
    if os.path.exists(os.path.join(killed, "run.json")) or os.path.exists(os.path.join(killed, "series.csv")):
        fail("the killed run had finished its outputs: the kill did not happen mid-run")
    part = os.path.join(killed, "series.csv.part")
    if not os.path.exists(part):
        fail("the killed run left no series.csv.part")
    with open(part, "ab") as f:
        f.write(b"9.99,0.5")  # a row cut off by the kill
    names = sorted(os.path.basename(p) for p in glob.glob(pattern))
    print("killed after %s" % ", ".join(names))

    if refusals:
        # Another scene: refused, naming the key, and nothing changed.
        before = {p: read(p) for p in glob.glob(os.path.join(killed, "**", "*"), recursive=True) if os.path.isfile(p)}
        p = run(base + ["--restart", killed, "--set", "run.end_time=0.25"], expect=2)
        if "end_time" not in p.stderr or "another scene" not in p.stderr:
            fail("the refusal of another scene does not name run.end_time:\n" + p.stderr)
        p = run(base + ["--restart", full], expect=2)
        if "no complete checkpoint" not in p.stderr:
            fail("the refusal of a folder without checkpoints says:\n" + p.stderr)
        after = {p: read(p) for p in glob.glob(os.path.join(killed, "**", "*"), recursive=True) if os.path.isfile(p)}
        if before != after:
            fail("a refused restart changed the run's folder")
        print("refused: another scene, a folder without checkpoints (exit 2, folder untouched)")

    # 4. The restart.
    p = run(base + ["--restart", killed] + checkpoints)
    b = state_hash(killed)
    with open(os.path.join(killed, "run.json")) as f:
        record = json.load(f)["restart"]
    print("restarted from %s (step %d, t = %.9g s): state hash %s" % (os.path.basename(record["checkpoint"]),
                                                                     record["step"], record["time"], b))
    if b != a:
        fail("state hash after the restart %s differs from the uninterrupted run's %s" % (b, a))
    if read(os.path.join(killed, "series.csv")) != read(os.path.join(full, "series.csv")):
        fail("series.csv after the restart differs from the uninterrupted run's")
    if xdmf_indices(killed) != xdmf_indices(full):
        fail("the snapshot indices after the restart differ from the uninterrupted run's: %s vs %s"
             % (sorted(xdmf_indices(killed)), sorted(xdmf_indices(full))))
    if maps(killed) != maps(full):
        fail("the run-out maps after the restart differ from the uninterrupted run's")
    print("PASS: A = B = %s, series.csv, %d snapshot indices and %d run-out maps byte-identical"
          % (a, len(xdmf_indices(full)), len(maps(full))))


if __name__ == "__main__":
    main()
