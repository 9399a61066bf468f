# Sphinx configuration of the gouge manual (MyST Markdown pages; built by scripts/build_manual.sh,
# `python3 -m sphinx -W -b html docs OUTDIR`, warnings are errors).
import re
from pathlib import Path

project = "gouge"
author = "the gouge authors"
copyright = "the gouge authors"
# The version is the one CMakeLists.txt declares, so the manual and `gouge --version` agree.
_cmake = (Path(__file__).resolve().parent.parent / "CMakeLists.txt").read_text()
release = re.search(r"project\(gouge VERSION ([0-9.]+)", _cmake).group(1)
version = release

extensions = ["myst_parser"]
source_suffix = {".md": "markdown"}
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

# Data folders written by scripts (accuracy sweeps, study results) are not pages; the pages that show
# their figures include the PNGs directly.
exclude_patterns = ["_build", "accuracy/**", "study-quick*/**"]

html_theme = "sphinx_rtd_theme"
html_title = f"gouge {release}"
html_show_sourcelink = False
html_static_path = ["_static"]
html_css_files = ["gouge.css"]

# Formulas render offline with Debian's libjs-mathjax (MathJax 2): scripts/build_manual.sh links it into
# the output's _static/mathjax. MyST marks each page "mathjax_ignore" and each formula "math" (the
# MathJax 3 way), so MathJax 2 is told the same with processClass. Without the package Sphinx loads
# MathJax 3 from its CDN.
if Path("/usr/share/javascript/mathjax/MathJax.js").exists():
    mathjax_path = "mathjax/MathJax.js?config=TeX-AMS_CHTML"
    mathjax2_config = {"tex2jax": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]],
                                   "processClass": "math", "ignoreClass": "tex2jax_ignore|mathjax_ignore"}}
