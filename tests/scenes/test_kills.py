"""SIGKILL in the middle of checkpoint writes (issue 17, Kills).

A tiny scene writes a checkpoint every step, so that the writes take most of a step's time. A
chain of runs is killed with SIGKILL at random (seeded) moments: each run starts from the newest
checkpoint the previous one left (the first from the scene), waits until it has written a
checkpoint of its own (past the start-up), then until the second or third write after it has
created its temporary, and is killed a random few milliseconds later, every rank at once. After
each kill the newest checkpoint must be the uninterrupted run's of that step, every dataset and
root attribute bit for bit, and a temporary left behind must be the one of the checkpoint in
flight (the kill landed inside its write, and it was not renamed). The chain's last run goes to
the end: then no temporary is left, every step has its checkpoint, the last one and every series
row are the uninterrupted run's bit for bit. The kills that left a temporary behind are counted
and must be at least half, so that the test shows that it hit writes rather than the steps
between them. The first temporary a kill leaves on one rank is given to --restart, which must
refuse it (exit 1, naming it), and so must it refuse a complete temporary (a kill between the
close and the rename: wetcd took it for a checkpoint before issue 17).

Killing one rank of a 2-rank run must end the whole job (mpirun and the other rank gone, no
hang), and its newest checkpoint must restart and end bit for bit as the uninterrupted run."""
import os
import random
import re
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from wetcd_post.series import read_series

MPIRUN = shutil.which("mpirun")

# 24 grains poured onto a floor; a checkpoint and a series row every step, no snapshots
SCENE = """\
name: kills
domain: {min: [0, 0, 0], max: [4, 4, 8], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 24, radius: 0.4, seed: 7, region_max: [4, 4, 4]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
solver: {tolerance: 1e-6, max_iterations: 100}
time: {dt: 0.01, steps: {steps}}
output: {every: 1, checkpoint_every: 1, snapshot_every: 0}
"""

KILLS = 10  # per rank count: 20 in all
# How long a checkpoint's temporary lives (created, written, flushed to the disk), measured on the
# two loaded cores: 3.5 to 19 ms on one rank (median 11 ms) and 19 to 54 ms on two (collective
# MPI-IO). The kill comes at a random moment up to WRITE_S after the temporary appeared, so that
# most kills land inside the write.
WRITE_S = {1: 0.006, 2: 0.02}
# On an idle machine a 2-rank write can begin and end between two looks of the poller, which then
# waits for the next one: the chain of 10 kills reached step 40 before its last kill (CI of
# 2026-12-21, and 3 of 3 runs here when idle), so two ranks get more steps.
STEPS = {1: 40, 2: 80}
CHECKPOINT = re.compile(r"^checkpoint_(\d{8})\.h5$")


def write_scene(tmp_path, ranks):
    scene = tmp_path / f"kills{ranks}.yaml"
    scene.write_text(SCENE.replace("{steps}", str(STEPS[ranks])))
    return scene


def command(wetcd_exe, ranks, args):
    base = [str(wetcd_exe)] if ranks == 1 else [MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(ranks),
                                                 str(wetcd_exe)]
    return base + [str(a) for a in args]


def launch(wetcd_exe, ranks, args, log):
    return subprocess.Popen(command(wetcd_exe, ranks, args), stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL)


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def rank_pids(proc, ranks, deadline):
    """The wetcd processes of the run: the process itself, or mpirun's children (Open MPI puts
    each rank in its own process group, so a signal to mpirun's group would miss them)."""
    if ranks == 1:
        return [proc.pid]
    while time.time() < deadline and proc.poll() is None:
        try:
            with open(f"/proc/{proc.pid}/task/{proc.pid}/children") as f:
                kids = [int(k) for k in f.read().split()]
        except FileNotFoundError:
            kids = []
        if len(kids) == ranks:
            return kids
        time.sleep(0.005)
    pytest.fail(f"mpirun did not start {ranks} ranks")


def checkpoints(out):
    found = {}
    for p in out.iterdir() if out.exists() else []:
        m = CHECKPOINT.match(p.name)
        if m:
            found[int(m.group(1))] = p
    return found


def newest(out):
    found = checkpoints(out)
    return max(found) if found else None


def contents(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
        out["attrs"] = {k: f.attrs[k] for k in f.attrs}
    return out


def assert_same_checkpoint(path, reference, what):
    a, b = contents(path), contents(reference)
    assert sorted(a) == sorted(b), (what, path)
    assert sorted(a["attrs"]) == sorted(b["attrs"]), (what, path)
    for key in b["attrs"]:
        assert np.array_equal(a["attrs"][key], b["attrs"][key]), (what, path, key)
    for name in b:
        if name != "attrs":
            assert a[name].dtype == b[name].dtype and a[name].shape == b[name].shape, (what, path, name)
            assert a[name].tobytes() == b[name].tobytes(), (what, path, name)


def assert_same_series(out, reference):
    sa, sb = read_series(out), read_series(reference)
    assert sorted(sa) == sorted(sb)
    assert np.array_equal(sa["step"], sb["step"])
    for column in sb:
        if column not in ("wall_seconds", "migrated"):  # these count from the start of each run
            assert sa[column].tobytes() == sb[column].tobytes(), column


_references = {}


@pytest.fixture
def reference(wetcd_exe, tmp_path_factory):
    """The uninterrupted run on 1 or 2 ranks (once per rank count for the module)."""
    def get(ranks):
        if ranks not in _references:
            base = tmp_path_factory.mktemp(f"reference{ranks}")
            scene = write_scene(base, ranks)
            proc = subprocess.run(command(wetcd_exe, ranks, ["run", scene, "--output", base / "out"]),
                                  capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
            assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
            assert sorted(checkpoints(base / "out")) == list(range(1, STEPS[ranks] + 1))
            _references[ranks] = base / "out"
        return _references[ranks]
    return get


def kill_during_a_write(wetcd_exe, ranks, args, out, after, rng, log, victims=None):
    """Starts the run, waits until it has written a checkpoint past `after` (its start-up is
    over), then until one of the next writes (chosen at random) has created its temporary,
    sleeps a random fraction of a typical write and sends SIGKILL to the ranks in `victims` (all
    by default). Returns the run's exit status and the seconds from the kill until the job and all
its ranks were gone."""
    proc = launch(wetcd_exe, ranks, args, log)
    deadline = time.time() + 120
    pids = rank_pids(proc, ranks, deadline)

    def wait_for(path):
        while not path.exists():
            assert proc.poll() is None, f"the run ended (exit {proc.returncode}) before {path.name}"
            assert time.time() < deadline, f"no {path.name}"
            time.sleep(0.0002)

    step = (after or 0) + 1
    wait_for(out / f"checkpoint_{step:08d}.h5")
    step += 1 + rng.randrange(2)
    # (a write that began and ended between two looks is passed over: the next one is taken)
    while not (out / f"checkpoint_{step:08d}.h5.tmp").exists():
        if (out / f"checkpoint_{step:08d}.h5").exists():
            step += 1
        assert proc.poll() is None, "the run ended before the kill: give the scene more steps"
        assert time.time() < deadline, f"no checkpoint_{step:08d}.h5.tmp"
        time.sleep(0.0002)
    time.sleep(rng.uniform(0, WRITE_S[ranks]))
    for pid in (pids if victims is None else [pids[v] for v in victims]):
        os.kill(pid, signal.SIGKILL)
    killed_at = time.time()
    try:
        rc = proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        for pid in pids:
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
        proc.kill()
        pytest.fail("the job did not end within 60 s of the kill")
    # no rank outlives the job (mpirun's orphans are reaped by init)
    gone_by = time.time() + 30
    while any(alive(p) for p in pids) and time.time() < gone_by:
        time.sleep(0.01)
    assert not any(alive(p) for p in pids), "a rank outlived the job"
    return rc, time.time() - killed_at


@pytest.mark.parametrize("ranks", [1, 2])
def test_sigkill_during_checkpoint_writes_restarts_bitwise(wetcd_exe, reference, ranks, tmp_path):
    if ranks > 1 and MPIRUN is None:
        pytest.skip("mpirun not installed")
    ref = reference(ranks)
    scene = write_scene(tmp_path, ranks)
    out = tmp_path / "chain"
    rng = random.Random(1700 + ranks)
    hits, refused = [], False
    started = time.time()
    with open(tmp_path / "log.txt", "w") as log:
        for kill in range(KILLS):
            start = newest(out)
            restart = [] if start is None else ["--restart", checkpoints(out)[start]]
            rc, _ = kill_during_a_write(wetcd_exe, ranks, ["run", scene, "--output", out, *restart], out, start,
                                     rng, log)
            assert rc != 0, f"kill {kill}: exit {rc}"
            step = newest(out)
            assert step is not None and step > (start or 0), (kill, start, step)
            # the newest renamed checkpoint is complete: the uninterrupted run's of its step
            assert_same_checkpoint(checkpoints(out)[step], ref / f"checkpoint_{step:08d}.h5", f"kill {kill}")
            left = sorted(p.name for p in out.glob("*.tmp"))
            # what a kill leaves is the temporary of the one checkpoint in flight, never renamed
            assert left in ([], [f"checkpoint_{step + 1:08d}.h5.tmp"]), (kill, step, left)
            if left:
                hits.append(kill)
                if not refused and ranks == 1:
                    # (complete or not: a temporary is never a checkpoint)
                    refused = True
                    tmp = out / left[0]
                    proc = subprocess.run(command(wetcd_exe, ranks, ["run", scene, "--output", tmp_path / "from_tmp",
                                                                     "--restart", tmp]),
                                          capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
                    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
                    assert str(tmp) in proc.stderr, proc.stderr[-2000:]
        # the chain's last run: from the newest checkpoint to the end
        last = checkpoints(out)[newest(out)]
        proc = subprocess.run(command(wetcd_exe, ranks, ["run", scene, "--output", out, "--restart", last]),
                              capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    print(f"{ranks} rank(s): {KILLS} kills, {len(hits)} inside a checkpoint write (kills {hits}), "
          f"{time.time() - started:.1f} s")
    # every step's checkpoint was written again after a kill cut it short: none is left half-way
    assert not list(out.glob("*.tmp"))
    assert sorted(checkpoints(out)) == list(range(1, STEPS[ranks] + 1))
    # (the series has every step's row: the steps between the checkpoints compared are compared
    # through it; reading every checkpoint with h5py would take 8 s)
    assert_same_checkpoint(out / f"checkpoint_{STEPS[ranks]:08d}.h5", ref / f"checkpoint_{STEPS[ranks]:08d}.h5",
                           "after the chain")
    assert_same_series(out, ref)
    assert refused or ranks > 1
    assert len(hits) >= KILLS // 2, f"only {len(hits)} of {KILLS} kills landed inside a checkpoint write"


def test_sigkill_of_one_rank_ends_the_job_and_the_last_checkpoint_restarts(wetcd_exe, reference, tmp_path):
    if MPIRUN is None:
        pytest.skip("mpirun not installed")
    ref = reference(2)
    scene = write_scene(tmp_path, 2)
    out = tmp_path / "one_rank_killed"
    # from the uninterrupted run's checkpoint a few steps before the end (fewer steps to wait for)
    begin = STEPS[2] - 12
    with open(tmp_path / "log.txt", "w") as log:
        # only rank 1 is killed: the job must end on its own (mpirun takes down rank 0)
        rc, ended_after = kill_during_a_write(wetcd_exe, 2, ["run", scene, "--output", out, "--restart",
                                                ref / f"checkpoint_{begin:08d}.h5"], out, begin, random.Random(17),
                                 log, victims=[1])
    print(f"rank 1 of 2 killed: the job ended {ended_after:.2f} s later (exit {rc})")
    assert rc != 0
    step = newest(out)
    assert step > begin
    assert_same_checkpoint(checkpoints(out)[step], ref / f"checkpoint_{step:08d}.h5", "one rank killed")
    proc = subprocess.run(command(wetcd_exe, 2, ["run", scene, "--output", out, "--restart", checkpoints(out)[step]]),
                          capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    for s in range(step, STEPS[2] + 1):
        assert_same_checkpoint(out / f"checkpoint_{s:08d}.h5", ref / f"checkpoint_{s:08d}.h5", "after the restart")
    assert not list(out.glob("*.tmp"))


def test_a_complete_temporary_is_not_taken_for_a_checkpoint(wetcd_exe, reference, run_wetcd, tmp_path):
    # What a kill after the temporary's close and before its rename leaves: a whole file under the
    # temporary's name, never flushed to the disk. wetcd restarted from it before issue 17.
    ref = reference(1)
    tmp = tmp_path / "checkpoint_00000021.h5.tmp"
    shutil.copy(ref / "checkpoint_00000020.h5", tmp)
    with h5py.File(tmp, "r") as f:
        assert f.attrs["complete"] == 1
    rc, _, err = run_wetcd(["run", write_scene(tmp_path, 1), "--output", tmp_path / "out", "--restart", tmp])
    assert rc == 1, err
    assert str(tmp) in err and "temporary" in err, err
