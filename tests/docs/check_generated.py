"""Checks the generated reference pages against the binary's own terminal output:
- `gouge keys --format markdown` lists exactly the keys of `gouge keys` (the text table), each in one
  table row of six cells (so no '|' in a range or a help text breaks the table);
- `gouge help --format markdown` has a section for every command `gouge help` lists, and every option
  a command's --help shows appears in that command's section.
Usage: python3 tests/docs/check_generated.py GOUGE_BINARY"""
import re
import subprocess
import sys


def run(gouge, *args):
    return subprocess.run([gouge, *args], check=True, capture_output=True, text=True).stdout


def cells(row):
    # a Markdown table row split on the pipes that are not escaped
    return [c.strip() for c in re.split(r"(?<!\\)\|", row.strip())[1:-1]]


def check_keys(gouge, problems):
    text_keys = []
    for line in run(gouge, "keys").splitlines()[1:]:
        if line and not line.startswith(("[[stages]]", " ")) and "." in line.split()[0]:
            text_keys.append(line.split()[0])
    md_keys = []
    for line in run(gouge, "keys", "--format", "markdown").splitlines():
        if line.startswith("| `"):
            row = cells(line)
            if len(row) != 6:
                problems.append(f"scene keys: row with {len(row)} cells instead of 6: {line}")
            md_keys.append(row[0].strip("`"))
    if sorted(md_keys) != sorted(text_keys):
        problems.append(f"scene keys: markdown {len(md_keys)} keys, text {len(text_keys)}; "
                        f"only in markdown {sorted(set(md_keys) - set(text_keys))}, "
                        f"only in text {sorted(set(text_keys) - set(md_keys))}")
    if len(text_keys) < 50:
        problems.append(f"scene keys: only {len(text_keys)} keys read from `gouge keys`")


def check_cli(gouge, problems):
    md = run(gouge, "help", "--format", "markdown")
    sections = {}
    for block in re.split(r"^#+ ", md, flags=re.M)[1:]:
        title, _, body = block.partition("\n")
        sections[title.strip("` ")] = body
    commands = ["gouge " + c for c in re.findall(r"^(\w[\w-]*)$", run(gouge, "help"), re.M)]
    if len(commands) < 8:
        problems.append(f"cli: only {len(commands)} commands read from `gouge help`")
    for cmd in commands + ["gouge bench throughput", "gouge bench accuracy"]:
        if cmd not in sections:
            problems.append(f"cli: no section for `{cmd}`")
            continue
        own_help = run(gouge, *cmd.split()[1:], "--help")
        for opt in set(re.findall(r"^\s+(--[\w-]+)", own_help, re.M)) - {"--help"}:
            if f"`{opt}`" not in sections[cmd]:
                problems.append(f"cli: `{cmd}` shows {opt} in --help but not in its section")
        for row in (l for l in sections[cmd].splitlines() if l.startswith("| `")):
            if len(cells(row)) != 4:
                problems.append(f"cli: `{cmd}`: row with {len(cells(row))} cells instead of 4: {row}")


def main(gouge):
    problems = []
    check_keys(gouge, problems)
    check_cli(gouge, problems)
    for p in problems:
        print(p)
    if problems:
        return 1
    print("generated reference pages: every key and every command and option present, tables well formed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
