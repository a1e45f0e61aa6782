"""The optional compiled loops (``dvsgrasp._caccel``): everything else is configured in pyproject.toml.

``optional=True``: where no C compiler is found the build warns and installs the pure-numpy package, which gives
the same answers, slower (docs/pipeline.md, "Speed").
"""

import os

from setuptools import Extension, setup

# no fused multiply-add: the compiled loops round each product as numpy does, so that they give the same floats
_ARGS = [] if os.name == "nt" else ["-ffp-contract=off"]

setup(ext_modules=[Extension("dvsgrasp._caccel", ["src/dvsgrasp/_caccel.c"], extra_compile_args=_ARGS, optional=True)])
