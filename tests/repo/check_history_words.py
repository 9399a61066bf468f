#!/usr/bin/env python3
"""Scans the source tree for words that narrate how the project was made and for references to
documents outside the repository (the rules are in history_patterns.txt next to this file).

  check_history_words.py [--root DIR]   list DIR's files (git ls-files in a git checkout, else a walk
                                        that skips build*/ and .git), print file:line for every match,
                                        exit 1 if there is any, 0 otherwise
  check_history_words.py --self-test    plant each rule's example in a scratch tree (not a git
                                        checkout) and check that exactly those lines are reported,
                                        that the rules' "ok" lines are not, and that build*/ is skipped
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PATTERNS = os.path.join(HERE, "history_patterns.txt")
MAX_BYTES = 5 << 20


def load_rules(path=PATTERNS):
    rules, examples, oks = [], [], []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if line.startswith("re: "):
                parts = line[4:].replace("{}", "").split("\t")
                if len(parts) != 3:
                    sys.exit(f"{path}:{n}: a rule is FLAGS<TAB>REGEX<TAB>EXAMPLE")
                flags = re.IGNORECASE if parts[0] == "i" else 0
                rules.append((re.compile(parts[1], flags), parts[1]))
                examples.append(parts[2])
            elif line.startswith("ok: "):
                oks.append(line[4:])
    return rules, examples, oks


def list_files(root):
    """Relative paths of the files to scan: git's list (tracked and untracked-not-ignored) in a git
    checkout, else every file outside build*/ and .git."""
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             capture_output=True, check=True)
        inside = subprocess.run(["git", "-C", root, "rev-parse", "--show-prefix"], capture_output=True, check=True)
        if inside.stdout.strip() == b"":
            return sorted({p.decode() for p in out.stdout.split(b"\0") if p})
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for d, subdirs, names in os.walk(root):
        subdirs[:] = [s for s in subdirs if s != ".git" and not s.startswith("build")]
        for name in names:
            files.append(os.path.relpath(os.path.join(d, name), root))
    return sorted(files)


def scan(root, rules):
    hits = []
    for rel in list_files(root):
        path = os.path.join(root, rel)
        if not os.path.isfile(path) or os.path.getsize(path) > MAX_BYTES:
            continue
        with open(path, "rb") as f:
            data = f.read()
        if b"\0" in data[:8192]:
            continue  # binary (images, HDF5)
        text = data.decode("utf-8", errors="replace")
        for n, line in enumerate(text.splitlines(), 1):
            for rx, src in rules:
                m = rx.search(line)
                if m:
                    hits.append((rel, n, m.group(0), src))
    return hits


def self_test():
    rules, examples, oks = load_rules()
    problems = []
    for ok in oks:
        for rx, src in rules:
            if rx.search(ok):
                problems.append(f"ok line {ok!r} matches {src!r}")
    with tempfile.TemporaryDirectory() as tmp:
        clean = os.path.join(tmp, "clean.md")
        with open(clean, "w") as f:
            f.write("\n".join(oks) + "\n")
        if scan(tmp, rules):
            problems.append("a tree of ok lines is reported")
        planted = os.path.join(tmp, "src", "planted.cpp")
        os.makedirs(os.path.dirname(planted))
        expected = set()
        with open(planted, "w") as f:
            f.write("// a clean first line\n")
            for k, example in enumerate(examples):
                f.write(f"// {example}\n")
                expected.add((os.path.join("src", "planted.cpp"), k + 2))
        os.makedirs(os.path.join(tmp, "build-x"))
        with open(os.path.join(tmp, "build-x", "log.txt"), "w") as f:
            f.write("\n".join(examples) + "\n")
        hits = scan(tmp, rules)
        found = {(h[0], h[1]) for h in hits}
        for miss in sorted(expected - found):
            problems.append(f"planted line {miss[0]}:{miss[1]} not reported")
        for extra in sorted(found - expected):
            problems.append(f"{extra[0]}:{extra[1]} reported but not planted")
        rc = subprocess.run([sys.executable, os.path.abspath(__file__), "--root", tmp], capture_output=True, text=True)
        if rc.returncode != 1 or "src/planted.cpp:2:" not in rc.stdout.replace(os.sep, "/"):
            problems.append(f"the command on the planted tree exited {rc.returncode} with {rc.stdout[:200]!r}")
    for p in problems:
        print("self-test:", p)
    print(f"self-test: {len(rules)} rules, {len(oks)} ok lines, {'FAILED' if problems else 'passed'}")
    return 1 if problems else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(HERE)))
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    rules, _, _ = load_rules()
    hits = scan(a.root, rules)
    for rel, n, word, src in hits:
        print(f"{rel}:{n}: '{word}' (rule {src})")
    files = len({h[0] for h in hits})
    print(f"{len(hits)} lines in {files} files narrate the work's history or cite a document outside the repository"
          if hits else "no history words and no outside references")
    return 1 if hits else 0


if __name__ == "__main__":
    sys.exit(main())
