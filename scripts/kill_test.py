#!/usr/bin/env python3
"""Kill test of the scan loop.

Runs `scanplan scan` of the block scene once uninterrupted, then again while
SIGKILLing it at a random moment inside each of its steps in turn: the
survey's fly and recon, then views, plan, fly, eval and recon of iteration 1,
and the report. A killed scanplan's COLMAP child (its own process group) must
end with it: a process still holding the folder's lock 5 s after a kill is a
failure (and is killed, so the test goes on). Each run resumes with the same
command. The final missions, views,
evaluations, poses and models must equal the uninterrupted run's byte for
byte, and report.json apart from its timings (seconds, seconds per photo,
and which steps an earlier run did), which no two runs share.

    scripts/kill_test.py [--work DIR] [--seed N]    (default build/kill_test, 1)

About 12 minutes on 2 cores; needs a built build/apps/scanplan/scanplan.
Exit 0 when a kill landed in every step, no COLMAP outlived a kill and every
file is equal.
"""
import argparse
import filecmp
import json
import os
import pathlib
import random
import re
import shutil
import signal
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
CLI = ROOT / "build/apps/scanplan/scanplan"
SCAN = ["scan", "--kind", "block", "--no-baseline"]
TARGETS = ["00/fly", "00/recon", "01/views", "01/plan", "01/fly", "01/eval", "01/recon", "report"]


def step_keys(times_path):
    """The steps' keys of times.json ("NN/step", no stages), in order, and seconds."""
    try:
        times = json.loads(times_path.read_text())
    except (OSError, ValueError):
        return {}
    return {k: v for k, v in times.items() if k.count("/") == 1}


def landed_in(out, keys):
    """The step a killed run was in: the first key its times.json lacks,
    "report" while report.md (the report's last file) is missing, else "done"."""
    done = step_keys(out / "times.json")
    for key in keys:
        if key not in done:
            return key
    return "done" if (out / "report.md").exists() else "report"


def lock_holders(out):
    """The processes with the folder's lock file open."""
    lock = str((out / ".scanplan.lock").resolve())
    holders = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
            if any(os.readlink(f"/proc/{pid}/fd/{fd}") == lock for fd in fds):
                holders.append(int(pid))
        except OSError:
            continue
    return holders


def orphans_after_kill(out):
    """Waits up to 5 s for every lock holder to end (a killed scanplan's COLMAP
    gets SIGKILL from the kernel); SIGKILLs and returns those that did not."""
    deadline = time.monotonic() + 5.0
    while lock_holders(out) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = lock_holders(out)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    time.sleep(0.2 if left else 0.0)
    return left


def untimed(value):
    timing = re.compile(r"(^|_)s$|seconds|_s_per_|^resumed$")
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if not timing.search(k)}
    if isinstance(value, list):
        return [untimed(v) for v in value]
    return value


def report(folder):
    """report.json without its timings, the folder's own name made one."""
    text = (folder / "report.json").read_text()
    for name in (str(folder.resolve()), str(folder)):
        text = text.replace(name, "WORK")
    return untimed(json.loads(text))


def compare(ref, out):
    patterns = ("iter_*/mission.json", "iter_*/views.json", "iter_*/eval.json", "iter_*/poses/*",
                "iter_*/recon/sparse/*", "iter_*/recon/*.ply")
    files = sorted(p.relative_to(ref) for pattern in patterns for p in ref.glob(pattern))
    bad = [str(rel) for rel in files if not filecmp.cmp(ref / rel, out / rel, shallow=False)]
    if report(ref) != report(out):
        bad.append("report.json (beyond its timings)")
    for name in bad:
        print(f"kill_test: {name} differs")
    print(f"kill_test: {len(files) + 1} files compared, {len(bad)} differ")
    return not bad


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", default=str(ROOT / "build/kill_test"))
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if not os.access(CLI, os.X_OK):
        sys.exit(f"kill_test: {CLI} is not built (scripts/build.sh)")
    rng = random.Random(args.seed)
    work = pathlib.Path(args.work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    ref, out = work / "ref", work / "killed"

    print(f"kill_test: the uninterrupted run ({ref})", flush=True)
    with open(work / "ref.log", "w") as log:
        subprocess.run([str(CLI), *SCAN, "--out", str(ref)], stdout=log, stderr=log, check=True)
    ref_steps = step_keys(ref / "times.json")
    keys = list(ref_steps)
    # The report: from times.json's last write to report.md's.
    ref_steps["report"] = (ref / "report.md").stat().st_mtime - (ref / "times.json").stat().st_mtime

    hit = set()
    orphans = 0
    log = open(work / "killed.log", "w")
    for target in TARGETS:
        if target in hit:
            continue
        before = keys[keys.index(target) - 1] if target != "report" else keys[-1]
        delay = rng.uniform(0.0, 0.5 * ref_steps[target])
        run = subprocess.Popen([str(CLI), *SCAN, "--out", str(out)], stdout=log, stderr=log,
                               start_new_session=True)
        # The step before the target recorded (1 ms polls), then the delay.
        while run.poll() is None and before not in step_keys(out / "times.json"):
            time.sleep(0.001)
        time.sleep(delay)
        if run.poll() is not None:
            print(f"kill_test: the run ended (exit {run.returncode}) before the kill meant for "
                  f"{target}", flush=True)
            if run.returncode != 0:
                return 1
            break
        os.killpg(run.pid, signal.SIGKILL)
        run.wait()
        left = orphans_after_kill(out)
        if left:
            print(f"kill_test: pid {left} still held the folder's lock 5 s after the kill",
                  flush=True)
            orphans += 1
        at = landed_in(out, keys)
        print(f"kill_test: kill meant for {target} after {delay:.3f} s landed in {at}", flush=True)
        if at != "done":
            hit.add(at)
    print("kill_test: resuming to the end", flush=True)
    subprocess.run([str(CLI), *SCAN, "--out", str(out)], stdout=log, stderr=log, check=True)
    missed = [t for t in TARGETS if t not in hit]
    for target in missed:
        print(f"kill_test: no kill landed in {target} (try another --seed)")
    same = compare(ref, out)
    return 0 if same and not missed and not orphans else 1


if __name__ == "__main__":
    sys.exit(main())
