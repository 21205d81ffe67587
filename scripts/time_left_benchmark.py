#!/usr/bin/env python3
"""How good is `tune`'s time left? Runs a study, timestamps each progress line
on stderr, and compares the estimate ("..., 12 s left") with the truth (the
time from that line to the end of the run).

    scripts/time_left_benchmark.py BUILD/cleggtune STUDY.yaml OUT_DIR [tune options...]

Prints the run's wall time and, for the lines after the first tenth of the run,
the largest relative error |estimate - truth| / truth (over the lines up to 90 %
of the run, where the truth is not a few seconds) and the largest error in
seconds over all of them; with --lines, every line with its estimate and truth.
"""
import re
import subprocess
import sys
import time

UNITS = [(r"(\d+) h (\d+) min", lambda h, m: 3600 * int(h) + 60 * int(m)),
         (r"(\d+) min (\d+) s", lambda m, s: 60 * int(m) + int(s)),
         (r"([\d.]+) s", lambda s: float(s))]


def seconds_left(line):
    m = re.search(r", ([^,]+) left$", line)
    if not m:
        return None
    for pattern, value in UNITS:
        u = re.fullmatch(pattern, m.group(1))
        if u:
            return value(*u.groups())
    return None


def main():
    args = sys.argv[1:]
    show = "--lines" in args
    args = [a for a in args if a != "--lines"]
    binary, study, out, rest = args[0], args[1], args[2], args[3:]
    start = time.monotonic()
    p = subprocess.Popen([binary, "tune", study, "--out", out, "--overwrite", "--no-figure"] + rest,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    lines = []
    for line in p.stderr:
        lines.append((time.monotonic() - start, line.rstrip("\n")))
    p.wait()
    total = time.monotonic() - start
    worst_rel, worst_abs = 0.0, 0.0
    for t, line in lines:
        est = seconds_left(line)
        truth = total - t
        if show:
            print(f"{t:8.2f} truth {truth:8.2f} est {est if est is not None else '-':>8}  {line}")
        if est is None or t < 0.1 * total:
            continue
        worst_abs = max(worst_abs, abs(est - truth))
        if t <= 0.9 * total:
            worst_rel = max(worst_rel, abs(est - truth) / truth)
    print(f"{study} {' '.join(rest)}: exit {p.returncode}, {total:.1f} s, {len(lines)} lines; after the first "
          f"tenth: worst relative error {100 * worst_rel:.0f} % (to 90 %), worst {worst_abs:.1f} s")


if __name__ == "__main__":
    main()
