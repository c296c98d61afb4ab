#!/usr/bin/env python3
"""Runs every command of the README's tour and compares its output with what the README shows.

The tour is the fenced ``sh`` block under "## A tour" in README.md. A line starting with ``$ `` is a
command (a trailing backslash continues it on the next line); the lines after it, up to the next
command, are its expected standard output, line by line. In an expected line, ``…`` stands for any
text (timings, paths), so that a README may elide what changes from run to run. A command must
exit 0. Commands run with bash in a scratch folder that holds links to the checkout's examples/ and
build tree, with the kinema program first on PATH, in the order the README gives them (later
commands may read what earlier ones wrote).

Usage: readme_tour.py SOURCE_DIR KINEMA_BINARY SCRATCH_DIR
"""
import os
import re
import shutil
import subprocess
import sys


def tour_blocks(readme):
    """The tour's commands: [(line number, command, [expected lines])]."""
    lines = readme.splitlines()
    try:
        start = lines.index("## A tour")
    except ValueError:
        sys.exit("README.md has no '## A tour' section")
    i = start + 1
    while i < len(lines) and not lines[i].startswith("```sh"):
        i += 1
    if i == len(lines):
        sys.exit("the tour has no ```sh block")
    i += 1
    commands = []
    while i < len(lines) and not lines[i].startswith("```"):
        line = lines[i]
        if line.startswith("$ "):
            number = i + 1
            command = line[2:]
            while command.endswith("\\"):
                i += 1
                command = command + "\n" + lines[i]
            commands.append((number, command, []))
        elif commands:
            commands[-1][2].append(line)
        elif line.strip():
            sys.exit(f"README.md:{i + 1}: tour text before the first command: {line!r}")
        i += 1
    return commands


def matches(expected, actual):
    pattern = ".*?".join(re.escape(part) for part in expected.split("…"))
    return re.fullmatch(pattern, actual) is not None


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    source, kinema, scratch = sys.argv[1:]
    with open(os.path.join(source, "README.md"), encoding="utf-8") as f:
        commands = tour_blocks(f.read())
    if not commands:
        sys.exit("the tour has no commands")
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    os.symlink(os.path.join(source, "examples"), os.path.join(scratch, "examples"))
    # The tour's first command names the program by its build path, as a user types it.
    program_dir = os.path.join(scratch, "build", "release", "apps", "kinema")
    os.makedirs(program_dir)
    os.symlink(os.path.abspath(kinema), os.path.join(program_dir, "kinema"))
    env = dict(os.environ)
    env["PATH"] = program_dir + os.pathsep + env.get("PATH", "")
    env["LC_ALL"] = "C.UTF-8"
    failures = 0
    for number, command, expected in commands:
        while expected and not expected[-1].strip():
            expected.pop()
        run = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=scratch, env=env,
                             capture_output=True, text=True)
        actual = run.stdout.splitlines()
        problem = None
        if run.returncode != 0:
            problem = f"exit status {run.returncode}; stderr:\n{run.stderr}"
        elif len(actual) != len(expected):
            problem = f"{len(actual)} lines of output, the README shows {len(expected)}"
        else:
            for k, (e, a) in enumerate(zip(expected, actual)):
                if not matches(e, a):
                    problem = f"output line {k + 1} differs"
                    break
        if problem:
            failures += 1
            print(f"README.md:{number}: $ {command}\n  {problem}")
            print("  README shows:\n" + "".join(f"    {e}\n" for e in expected), end="")
            print("  the command printed:\n" + "".join(f"    {a}\n" for a in actual), end="")
        else:
            print(f"README.md:{number}: ok: {command.splitlines()[0][:90]}")
    print(f"{len(commands) - failures} of {len(commands)} tour commands print what the README shows")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
