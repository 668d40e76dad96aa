"""Every command in README.md and docs/*.md is one that runs: a test, not a promise.

In each shell code block: a `dyra ...` synopsis (with placeholders such as FILE or [--flag]) must name
a command that exists and only flags its --help lists; a concrete `dyra ...` command is run, in page
order, in a scratch copy of configs/, models/ and results/ (exit 0 expected); `./run.sh JOB` must be
one of run.sh's jobs and `./test.sh --FLAG` one of test.sh's flags. Other lines (cmake, comments,
expected output) are not commands of dyra and are left alone.
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

SOURCE = os.environ["DYRA_SOURCE_DIR"]
os.environ.setdefault("SLURM_CPUS_PER_TASK", "2")
CLI = os.environ["DYRA_CLI"]
PAGES = ["README.md"] + sorted(os.path.join("docs", f) for f in os.listdir(os.path.join(SOURCE, "docs"))
                               if f.endswith(".md"))
PLACEHOLDER = re.compile(r"\[|\.\.\.|(^|\s)[A-Z][A-Z0-9_]*(\s|$|=)|\|")


def commands(text):
    """(line number, command) for every line of the page's shell blocks, continuations joined."""
    out, shell, inside, pending, start = [], False, False, "", 0
    for number, raw in enumerate(text.split("\n"), 1):
        if raw.strip().startswith("```"):
            inside = not inside
            shell = inside and raw.strip()[3:] in ("sh", "bash", "console", "")
            pending = ""
            continue
        if not shell:
            continue
        line = raw.strip()
        if line.startswith("$ "):
            line = line[2:]
        if pending:
            line = pending + " " + line
        elif not line or line.startswith("#"):
            continue
        else:
            start = number
        if line.endswith("\\"):
            pending = line[:-1].strip()
            continue
        if line.startswith("[") and out and out[-1][0] >= number - 8:  # a synopsis' next line of options
            out[-1] = (out[-1][0], out[-1][1] + " " + line)
            continue
        out.append((start, line))
        pending = ""
    return out


def strip_comment(line):
    return re.split(r"\s#\s|\s#$", line, maxsplit=1)[0].strip()


def dyra_words(line):
    """The words after `dyra` when the line runs dyra (directly, or under srun/mpirun), else None."""
    first = line.split()[0] if line.split() else ""
    if first not in ("dyra", "./build/dyra", "build/dyra", "srun", "mpirun"):
        return None
    words = shlex.split(strip_comment(line))
    for i, w in enumerate(words):
        if w in ("dyra", "./build/dyra", "build/dyra"):
            return words[i + 1:]
        if w not in ("srun", "mpirun") and not w.startswith("-") and not w.isdigit():
            return None
    return None


def main():
    failures = []
    helps = {}
    run_sh = open(os.path.join(SOURCE, "run.sh")).read()
    test_sh = open(os.path.join(SOURCE, "test.sh")).read()
    counted = {"synopses": 0, "run": 0, "jobs": 0}
    for page in PAGES:
        text = open(os.path.join(SOURCE, page)).read()
        with tempfile.TemporaryDirectory() as scratch:
            for d in ("configs", "models", "results"):
                shutil.copytree(os.path.join(SOURCE, d), os.path.join(scratch, d))
            for number, line in commands(text):
                where = f"{page}:{number}"
                bare = strip_comment(line)
                if bare.startswith("./run.sh"):
                    job = bare.split()[1] if len(bare.split()) > 1 else ""
                    if job and f'"$1" == "{job}"' not in run_sh and job not in helps.get("", ""):
                        failures.append(f"{where}: ./run.sh {job}: not a job of run.sh")
                    counted["jobs"] += 1
                    continue
                if bare.startswith("./test.sh"):
                    for flag in re.findall(r"--[a-z][a-z-]*", bare):
                        if flag not in test_sh:
                            failures.append(f"{where}: ./test.sh {flag}: test.sh has no such option")
                    counted["jobs"] += 1
                    continue
                words = dyra_words(line)
                if not words:
                    continue
                command = words[0]
                if command not in helps:
                    h = subprocess.run([CLI, command, "--help"], capture_output=True, text=True)
                    helps[command] = h.stdout if h.returncode == 0 else None
                if helps[command] is None:
                    failures.append(f"{where}: dyra {command}: no such command")
                    continue
                for flag in re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", " ".join(words)):
                    if not re.search(re.escape(flag) + r"\b", helps[command]):
                        failures.append(f"{where}: dyra {command} has no flag {flag}")
                if PLACEHOLDER.search(bare.split(" ", 1)[1] if " " in bare else ""):
                    counted["synopses"] += 1
                    continue
                # A batch script's variables as a 2-core node would set them.
                words = [os.path.expandvars(w) for w in words]
                r = subprocess.run([CLI] + words, cwd=scratch, capture_output=True, text=True, timeout=600)
                counted["run"] += 1
                if r.returncode != 0:
                    failures.append(f"{where}: `{bare}` exited {r.returncode}: {r.stderr.strip()[:300]}")
    print(f"docs_commands: {counted['run']} commands run, {counted['synopses']} synopses checked against --help, "
          f"{counted['jobs']} run.sh/test.sh lines checked, in {len(PAGES)} pages")
    for f in failures:
        print("FAIL", f)
    return 1 if failures or counted["run"] == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
