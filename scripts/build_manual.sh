#!/usr/bin/env bash
# Builds the manual (Sphinx + MyST, docs/) as HTML with warnings as errors.
# Usage: bash scripts/build_manual.sh [OUTDIR]   (default build/docs; open OUTDIR/index.html)
# Exit code 77 when Sphinx, myst-parser or the Read-the-Docs theme is not importable (CTest: skipped);
# scripts/install-deps.sh installs them (python3-sphinx, python3-myst-parser, python3-sphinx-rtd-theme).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/build/docs}"
# Debian's python3-* packages install into the system interpreter, which a pyenv or venv python3 on PATH hides.
python="${GOUGE_PYTHON:-/usr/bin/python3}"
[ -x "$python" ] || python=python3
if ! "$python" -c "import sphinx, myst_parser, sphinx_rtd_theme" 2>/dev/null; then
  echo "build_manual: $python cannot import sphinx, myst_parser and sphinx_rtd_theme; run scripts/install-deps.sh" >&2
  exit 77
fi
"$python" -m sphinx -W --keep-going -E -q -b html "$root/docs" "$out"
# The local MathJax that conf.py names (Debian's libjs-mathjax), linked rather than copied (41 MB).
if [ -f /usr/share/javascript/mathjax/MathJax.js ]; then ln -sfn /usr/share/javascript/mathjax "$out/_static/mathjax"; fi
echo "build_manual: $out/index.html"
