#!/usr/bin/python3
"""Run by expect.py (--python-check) in the directory of the run_sph test (1000 SPH particles,
16 steps, every particle active in every step): task_times.txt must hold one line per kind of
task run, with the rebuilds and the rest; the kinds made once per active cell per step (density,
ghost, force, second half kick, time step) the same number of times, at least once a step;
the drift at least as often; and the shares summing to 1."""

import re
import sys

errors = []
with open("task_times.txt") as f:
    text = f.read()
head = re.search(r"^# Kestrel task times over (\d+) steps on (\d+) thread", text, re.M)
if not head:
    errors.append("task_times.txt: no header line naming the steps and threads")
rows = {}
for line in text.splitlines():
    if line.startswith("#") or not line.strip():
        continue
    kind, tasks, seconds, share = line.split()
    rows[kind] = (int(tasks), float(seconds), float(share))
per_cell = ["compute_density", "finish_density", "compute_force", "kick_second_half",
            "compute_time_step"]
for kind in per_cell + ["drift_particles", "rebuilds", "other"]:
    if kind not in rows:
        errors.append(f"task_times.txt: no line for {kind}")
if not errors:
    steps = int(head.group(1))
    counts = {rows[k][0] for k in per_cell}
    if len(counts) != 1:
        errors.append(f"per-cell kinds run different numbers of times: "
                      f"{ {k: rows[k][0] for k in per_cell} }")
    elif counts.pop() < steps:
        errors.append(f"compute_force ran {rows['compute_force'][0]} times in {steps} steps")
    if rows["drift_particles"][0] < rows["compute_density"][0]:
        errors.append("fewer drifts than density tasks")
    if any(s < 0 or sh < 0 for _, s, sh in rows.values()):
        errors.append("a negative time or share")
    total = sum(sh for _, _, sh in rows.values())
    if abs(total - 1.0) > 2e-3:
        errors.append(f"the shares sum to {total}, not 1")
    if rows["compute_force"][1] <= 0:
        errors.append("compute_force took no time")
for e in errors:
    print("check_task_times.py: " + e)
sys.exit(1 if errors else 0)
