"""The optional compiled loops (``dvsgrasp._caccel``): everything else is configured in pyproject.toml.

``optional=True``: where no C compiler is found the build warns and installs the pure-numpy package, which gives
the same answers, slower (docs/pipeline.md, "Speed").
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension("dvsgrasp._caccel", ["src/dvsgrasp/_caccel.c"], optional=True)])
