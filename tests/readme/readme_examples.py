#!/usr/bin/python3
"""Runs the README's examples as written, so that they cannot rot.

Usage: readme_examples.py --repo SRC --build BUILD [--work DIR] [--list] [--only N]

Every fenced code block of README.md is one of:

- ```sh     run with bash (-e -u -o pipefail) from a scratch copy of the repository root (its
            top-level folders are symlinks into SRC, `build` is a symlink to BUILD), in README
            order, so a block may use what an earlier block wrote; background jobs (`cmd &`) must
            end by themselves within the block's time limit, else the block fails;
- ```python run with /usr/bin/python3 from the same folder, PYTHONPATH=build/python;
- any block preceded by `<!-- readme: file PATH -->`: must be byte-identical to the repository
  file PATH (so an example shown in the README is the file shipped);
- any block preceded by `<!-- readme: skip REASON -->`: not run (the REASON must be given: e.g.
  the commands that themselves run this test, or need hardware);
- a block preceded by `<!-- readme: output -->`: must equal what the block run just before it
  printed on stdout (so figures quoted from a command's output are the ones it prints);
- any other language (text, output): shown output, not run.

A Markdown table preceded by `<!-- readme: table PATH [HEADING] -->` must equal the table in the
file PATH written by an earlier block (the first table after the line `### HEADING` when a heading
is given), e.g. Table I as `supertwist paper` writes it, so that the README shows the numbers the
commands give.

Every path the README mentions under a repository folder (scenarios/, examples/, campaigns/,
docs/, lib/, apps/, python/, tests/, bench/, fuzz/, scripts/) must exist, and every `--option`
of an inline command `supertwist SUBCOMMAND ...` must be one that SUBCOMMAND's --help lists (and
every .yaml file it names must be in the repository, unless it is under out/).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

PYTHON = "/usr/bin/python3"
FOLDERS = ("scenarios", "examples", "campaigns", "docs", "lib", "apps", "python", "tests", "bench",
           "fuzz", "scripts")
DIRECTIVE = re.compile(r"^<!--\s*readme:\s*(file|skip|table|output)\s*(.*?)\s*-->\s*$")
FENCE = re.compile(r"^(\s*)```(\S*)\s*$")


class Block:
    def __init__(self, lang: str, text: str, line: int, directive: tuple[str, str] | None):
        self.lang, self.text, self.line, self.directive = lang, text, line, directive

    def describe(self) -> str:
        first = self.text.strip().splitlines()[0] if self.text.strip() else ""
        return f"README.md:{self.line} ```{self.lang} {first[:70]}"


class Table:
    def __init__(self, text: str, line: int, path: str):
        self.text, self.line, self.path = text, line, path


def parse(readme: str) -> tuple[list[Block], list[Table]]:
    lines = readme.splitlines(keepends=True)
    blocks: list[Block] = []
    tables: list[Table] = []
    pending: tuple[str, str] | None = None
    i = 0
    while i < len(lines):
        stripped = lines[i].strip()
        d = DIRECTIVE.match(stripped)
        if d:
            pending = (d.group(1), d.group(2))
            i += 1
            continue
        m = FENCE.match(lines[i])
        if m:
            indent, lang, start = m.group(1), m.group(2), i + 1
            body = []
            i += 1
            while i < len(lines) and not re.match(r"^\s*```\s*$", lines[i]):
                body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i])
                i += 1
            if i >= len(lines):
                raise SystemExit(f"README.md:{start}: code block never closed")
            blocks.append(Block(lang, "".join(body), start, pending))
            pending = None
            i += 1
            continue
        if pending and pending[0] == "table" and stripped.startswith("|"):
            start = i + 1
            rows = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                rows.append(lines[i].strip() + "\n")
                i += 1
            tables.append(Table("".join(rows), start, pending[1]))
            pending = None
            continue
        if stripped and pending:
            raise SystemExit(f"README.md:{i + 1}: a '{pending[0]}' directive must be followed by its block or table")
        i += 1
    return blocks, tables


def make_sandbox(repo: str, build: str, work: str) -> str:
    root = os.path.join(work, "repo")
    if os.path.exists(root):
        shutil.rmtree(root)
    os.makedirs(root)
    for name in os.listdir(repo):
        if name in (".git", "build", "out") or name.startswith("build-"):
            continue
        os.symlink(os.path.join(repo, name), os.path.join(root, name))
    os.symlink(os.path.abspath(build), os.path.join(root, "build"))
    return root


def run_process(argv: list[str], cwd: str, env: dict, timeout: float) -> tuple[int, str, str]:
    """Runs argv in its own session; the block fails if anything it started is still alive at
    the end (a background job that never ends by itself). Returns (status, stdout + stderr as they
    came, stdout alone)."""
    with tempfile.TemporaryFile(mode="w+") as out, tempfile.TemporaryFile(mode="w+") as stdout:
        # stdout goes to both: through tee, so that the combined text keeps its order
        p = subprocess.Popen(argv, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=out,
                             start_new_session=True, text=True)


        def pump():
            for line in p.stdout:
                out.write(line)
                stdout.write(line)
        th = threading.Thread(target=pump)
        th.start()
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
            th.join()
            out.seek(0)
            return 124, out.read() + f"\n(timed out after {timeout:.0f} s)", ""
        # Anything left in the session (a background job) must be gone too.
        deadline = time.monotonic() + 5.0
        leftover = False
        while True:
            try:
                os.killpg(p.pid, 0)
            except ProcessLookupError:
                break
            if time.monotonic() > deadline:
                leftover = True
                os.killpg(p.pid, signal.SIGKILL)
                break
            time.sleep(0.1)
        th.join()
        out.seek(0)
        stdout.seek(0)
        text, printed = out.read(), stdout.read()
        if leftover and rc == 0:
            return 125, text + "\n(a background process was still running after the block ended)", printed
        return rc, text, printed


def check_paths(readme: str, repo: str) -> list[str]:
    errors = []
    pattern = re.compile(r"(?<![\w./-])((?:%s)/[\w.+*/-]*[\w*])" % "|".join(FOLDERS))
    for n, line in enumerate(readme.splitlines(), 1):
        for m in pattern.finditer(line):
            path = m.group(1)
            if "*" in path or "<" in path:
                base = path.split("*")[0].split("<")[0].rstrip("/")
                base = base if os.path.isdir(os.path.join(repo, base)) else os.path.dirname(base)
                if not os.path.isdir(os.path.join(repo, base)):
                    errors.append(f"README.md:{n}: {path}: no such folder in the repository")
                continue
            if not os.path.exists(os.path.join(repo, path)):
                errors.append(f"README.md:{n}: {path}: no such file in the repository")
    return errors


def check_inline_options(readme: str, supertwist: str, repo: str) -> list[str]:
    errors = []
    helps: dict[str, str] = {}
    for n, line in enumerate(readme.splitlines(), 1):
        for span in re.findall(r"`([^`]+)`", line):
            m = re.match(r"^(?:time\s+)?(?:build/apps/)?supertwist\s+([a-z][a-z-]*)(.*)$", span.strip())
            if not m:
                continue
            sub, rest = m.group(1), m.group(2)
            if sub not in helps:
                p = subprocess.run([supertwist, sub, "--help"], capture_output=True, text=True)
                if p.returncode != 0:
                    errors.append(f"README.md:{n}: `{span}`: '{sub}' is not a subcommand")
                    helps[sub] = ""
                    continue
                helps[sub] = p.stdout
            for f in re.findall(r"(?<![\w./-])([\w./-]+\.ya?ml)(?![\w.-])", rest):
                placeholder = os.path.basename(f).split(".")[0].isupper()  # SCENARIO.yaml
                if not (placeholder or f.startswith(("out/", "DIR/", "/")) or os.path.exists(os.path.join(repo, f))):
                    errors.append(f"README.md:{n}: `{span}`: {f}: no such file in the repository")
            for opt in re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", rest):
                if helps[sub] and not re.search(r"(?<![\w-])" + re.escape(opt) + r"(?![\w-])", helps[sub]):
                    errors.append(f"README.md:{n}: `{span}`: {opt} is not an option of 'supertwist {sub}'")
    return errors


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repo", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", help="scratch folder (default: a temporary one, removed afterwards)")
    ap.add_argument("--list", action="store_true", help="list the blocks and what is done with each")
    ap.add_argument("--only", type=int, action="append", help="run only the block starting at this README line")
    ap.add_argument("--timeout", type=float, default=600.0, help="per block [s]")
    a = ap.parse_args()

    repo = os.path.abspath(a.repo)
    with open(os.path.join(repo, "README.md"), encoding="utf-8") as f:
        readme = f.read()
    blocks, tables = parse(readme)
    if a.list:
        for b in blocks:
            what = b.directive[0] + " " + b.directive[1] if b.directive else (
                "run" if b.lang in ("sh", "python") else "shown")
            print(f"{b.describe()}  -> {what}")
        for t in tables:
            print(f"README.md:{t.line} table -> same as {t.path}")
        return 0

    errors = check_paths(readme, repo)
    supertwist = os.path.join(os.path.abspath(a.build), "apps", "supertwist")
    errors += check_inline_options(readme, supertwist, repo)

    work = a.work or tempfile.mkdtemp(prefix="readme-examples-")
    root = make_sandbox(repo, a.build, work)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(root, "build", "python")
    env.pop("SUPERTWIST_PYTHON", None)
    ran = 0
    last_stdout: str | None = None
    for b in blocks:
        if a.only and b.line not in a.only:
            continue
        kind = b.directive[0] if b.directive else None
        if kind == "skip":
            if not b.directive[1]:
                errors.append(f"{b.describe()}: 'skip' needs a reason")
            continue
        if kind == "output":
            if last_stdout is None:
                errors.append(f"{b.describe()}: 'output' follows no block that was run")
            elif last_stdout != b.text:
                errors.append(f"{b.describe()}: differs from what the block before printed:\n" +
                              "\n".join("    " + l for l in last_stdout.splitlines()))
            continue
        if kind == "file":
            path = os.path.join(repo, b.directive[1])
            try:
                with open(path, encoding="utf-8") as f:
                    shipped = f.read()
            except OSError as e:
                errors.append(f"{b.describe()}: {b.directive[1]}: {e.strerror}")
                continue
            if shipped != b.text:
                errors.append(f"{b.describe()}: differs from {b.directive[1]} (the README must show the shipped file)")
            continue
        if b.lang == "sh":
            argv = ["bash", "-euo", "pipefail", "-c", b.text]
        elif b.lang == "python":
            argv = [PYTHON, "-c", b.text]
        else:
            continue
        t0 = time.monotonic()
        rc, out, last_stdout = run_process(argv, root, env, a.timeout)
        ran += 1
        status = "ok" if rc == 0 else f"FAILED (exit {rc})"
        print(f"{b.describe()}: {status} in {time.monotonic() - t0:.1f} s", flush=True)
        if rc != 0:
            errors.append(f"{b.describe()}: exit {rc}\n" + "\n".join("    " + l for l in out.splitlines()[-40:]))
    for t in tables:
        if a.only:
            break
        rel, _, heading = t.path.partition(" ")
        path = os.path.join(root, rel)
        try:
            with open(path, encoding="utf-8") as f:
                produced = f.read()
        except OSError as e:
            errors.append(f"README.md:{t.line}: table: {rel}: {e.strerror} (no earlier block wrote it)")
            continue
        lines = produced.splitlines()
        if heading:
            marks = [k for k, l in enumerate(lines) if l.strip() == "### " + heading]
            if not marks:
                errors.append(f"README.md:{t.line}: table: {rel} has no heading '### {heading}'")
                continue
            lines = lines[marks[0] + 1:]
            while lines and not lines[0].strip().startswith("|"):
                lines = lines[1:]
            end = next((k for k, l in enumerate(lines) if not l.strip().startswith("|")), len(lines))
            lines = lines[:end]
        want = "".join(l.strip() + "\n" for l in lines if l.strip().startswith("|"))
        if want != t.text:
            errors.append(f"README.md:{t.line}: the table differs from {t.path}, as the commands now write it:\n{want}")
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)
    for e in errors:
        print("error: " + e, file=sys.stderr)
    print(f"{ran} blocks run, {len(tables)} tables compared, {len(errors)} problems")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
