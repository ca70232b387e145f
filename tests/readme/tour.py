#!/usr/bin/env python3
"""Re-run the README's tour blocks and put their real output back.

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
  tests/readme/tour.py [--check] [README.md]   (--check: exit 1 when a block differs)
Commands run as written: `vcoil` is build/vcoil (PATH gets build/ first)."""
import os, re, subprocess, sys

MARK = "@@VCOIL_TOUR_%d@@"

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

def commands(body):
    cmds, k = [], 0
    while k < len(body):
        if body[k].startswith("$ "):
            c = [body[k][2:]]
            while c[-1].endswith("\\") and k + 1 < len(body):
                k += 1
                c.append(body[k])
            cmds.append("\n".join(c))
        k += 1
    return cmds

def outputs(body):
    """Each command's old output lines, by command."""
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

def run(cmds, stderr):
    script = ["exec 2>&1"] if stderr else []
    for n, c in enumerate(cmds):
        # the marker keeps $? for a following `echo $?`
        script.append("__rc=$?; echo '%s'; (exit $__rc)" % (MARK % n))
        script.append(c)
    env = dict(os.environ, PATH=os.path.abspath("build") + ":" + os.environ["PATH"])
    p = subprocess.run(["sh", "-c", "\n".join(script)], capture_output=True, text=True, env=env)
    outs = re.split(r"@@VCOIL_TOUR_\d+@@\n", p.stdout)[1:]
    return outs

def main():
    check = "--check" in sys.argv
    args = [a for a in sys.argv[1:] if a != "--check"]
    path = args[0] if args else "README.md"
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
        res = run(cmds, "stderr" in mode)
        olds = outputs(body)
        new = []
        for c, r in zip(cmds, res):
            new += ["$ " + c.split("\n")[0]] + c.split("\n")[1:]
            got = r.rstrip("\n").split("\n") if r.strip() else []
            was = olds.get(c, [])
            if "select" in mode:
                got = select(was, got)
            if was and not got:
                sys.stderr.write("README: '%s' printed nothing; its old lines are kept\n" % c[:60])
                got = was
            new += got
        if new != body:
            changed += 1
            sys.stderr.write("README block at line %d changed: %s\n" % (a + 1, cmds[0][:70]))
        out += new
    out += lines[last:]
    if check:
        sys.exit(1 if changed else 0)
    open(path, "w").write("\n".join(out))

main()
