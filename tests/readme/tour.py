#!/usr/bin/env python3
"""Re-run the tour blocks of README.md and docs/tour.md and put their real output back.

A block is a ``` fence whose first line starts with "$ ". Each "$ " line (with
its "\\" continuation lines) is run in one sh per block, from the repository
root, and the lines up to the next "$ " line are replaced by what it printed on
stdout. A line `<!-- tour: MODE -->` just before the fence changes that:
  keep    leave the block alone;
  stderr  show stdout and stderr together (error messages);
  select  the block shows selected lines: each old line takes the next output
          line of the same shape (numbers replaced by #), "..." lines stay;
  several modes may be given ("select stderr").
Usage:
  tests/readme/tour.py [--check] [FILE.md...]   (default README.md docs/tour.md)
  --check: write nothing; exit 1 when a block's output differs (wall-clock figures and
  UTC date stamps aside: TIMING below) or a command printed nothing (it failed).
Commands run as written: `vcoil` is build/vcoil (PATH gets build/ first), from a scratch
folder that links every entry of the repository root except out/, so each run starts
from an empty out/ (the tour writes its files there) whatever an earlier run left."""
import os, re, shutil, subprocess, sys, tempfile

MARK = "@@VCOIL_TOUR_%d@@"
# What differs from run to run without the code changing: CPU and wall-clock times,
# rates, the loop's measured time, fit --update's UTC stamps.
TIMING = [r"[\d.]+(e[-+]?\d+)? (s|ms|us) CPU", r"mesh [\d.]+ s, solve [\d.]+ s",
          r"[\d.]+ s \([\d.]+ triangles/s\)", r"loop time .*", r"[\d.e+]+ us with preemption",
          r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", r"in [\d.]+ s\b", r"[\d.]+ s (wall|elapsed)"]

def untimed(lines):
    out = []
    for line in lines:
        for t in TIMING:
            line = re.sub(t, "<time>", line)
        out.append(line)
    return out

def blocks(lines):
    i = 0
    while i < len(lines):
        if lines[i].startswith("```") and i + 1 < len(lines) and lines[i + 1].startswith("$ "):
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            m = re.match(r"<!-- tour: ([\w ]+) -->", lines[i - 1]) if i > 0 else None
            yield i + 1, j, m.group(1).split() if m else []
            i = j + 1
        else:
            i += 1

def outputs(body):
    """The block's commands in order, each with its old output lines."""
    res, cur, k = {}, None, 0
    while k < len(body):
        if body[k].startswith("$ "):
            c = [body[k][2:]]
            while c[-1].endswith("\\") and k + 1 < len(body):
                k += 1
                c.append(body[k])
            cur = "\n".join(c)
            res[cur] = []
        elif cur is not None:
            res[cur].append(body[k])
        k += 1
    return res

def commands(body):
    return list(outputs(body))

def select(was, got):
    """The old lines' structure with the new values: each old line (in order) takes the
    next new line of the same shape; "..." lines stay; old lines not found are dropped."""
    out, pos = [], 0
    for ol in was:
        if ol.strip() == "...":
            out.append(ol)
            continue
        for j in range(pos, len(got)):
            if shape(got[j]) == shape(ol):
                out.append(got[j])
                pos = j + 1
                break
    return out

def shape(line):
    line = line.replace("out/run/", "out/")  # the run example's folder moved
    return re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "#", line)

def run(cmds, stderr, cwd):
    script = ["exec 2>&1"] if stderr else []
    for n, c in enumerate(cmds):
        # the marker keeps $? for a following `echo $?`
        script.append("__rc=$?; echo '%s'; (exit $__rc)" % (MARK % n))
        script.append(c)
    env = dict(os.environ, PATH=os.path.abspath("build") + ":" + os.environ["PATH"])
    p = subprocess.run(["sh", "-c", "\n".join(script)], capture_output=True, text=True, env=env,
                       cwd=cwd)
    outs = re.split(r"@@VCOIL_TOUR_\d+@@\n", p.stdout)[1:]
    return outs

def scratch():
    """A folder with every entry of the repository root linked, and an empty out/."""
    d = tempfile.mkdtemp(prefix="vcoil_tour_")
    for e in os.listdir("."):
        if e != "out":
            os.symlink(os.path.abspath(e), os.path.join(d, e))
    os.mkdir(os.path.join(d, "out"))
    return d

def tour(path, check, cwd):
    """Re-run one file's blocks; the number that differ (or printed nothing)."""
    lines = open(path).read().split("\n")
    out, last, changed = [], 0, 0
    for a, b, mode in blocks(lines):
        body = lines[a:b]
        out += lines[last:a]
        last = b
        if "keep" in mode:
            out += body
            continue
        cmds = commands(body)
        res = run(cmds, "stderr" in mode, cwd)
        olds = outputs(body)
        new, silent = [], 0
        for c, r in zip(cmds, res):
            new += ["$ " + c.split("\n")[0]] + c.split("\n")[1:]
            got = r.rstrip("\n").split("\n") if r.strip() else []
            was = olds.get(c, [])
            if "select" in mode:
                got = select(was, got)
            if was and not got:
                sys.stderr.write("%s: '%s' printed nothing; its old lines are kept\n" % (path, c[:60]))
                got = was
                silent += 1
            new += got
        if untimed(new) == untimed(body):
            new = body  # only wall-clock figures moved: the page keeps its text
        if new != body or (check and silent):
            changed += 1
            sys.stderr.write("%s block at line %d changed: %s\n" % (path, a + 1, cmds[0][:70]))
            if check:
                for o, n in zip(untimed(body), untimed(new)):
                    if o != n:
                        sys.stderr.write("  was: %s\n  now: %s\n" % (o, n))
                        break
        out += new
    out += lines[last:]
    if not check:
        open(path, "w").write("\n".join(out))
    return changed

def main():
    check = "--check" in sys.argv
    paths = [a for a in sys.argv[1:] if a != "--check"] or ["README.md", "docs/tour.md"]
    cwd = scratch()
    try:
        changed = sum(tour(p, check, cwd) for p in paths)
    finally:
        shutil.rmtree(cwd)
    if check:
        print("tour: %d block(s) differ" % changed)
        sys.exit(1 if changed else 0)

main()
