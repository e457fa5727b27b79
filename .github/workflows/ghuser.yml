# Builds the Grasshopper user objects (.ghuser) of gh_components/ for Rhino 8 (CPython 3 script components).
# compas-actions.ghpython_components runs componentize_cpy.py, which needs Windows, NuGet (it fetches
# GH_IO.dll from the Grasshopper package) and a CPython with pythonnet; it creates one level of target folder.
name: ghuser

on:
  push:
    paths:
      - "gh_components/**"
      - ".github/workflows/ghuser.yml"
  pull_request:
    paths:
      - "gh_components/**"
  workflow_dispatch:

jobs:
  build-cpython-ghuser:
    runs-on: windows-latest
    steps:
      - uses: actions/checkout@v4

      - uses: NuGet/setup-nuget@v2

      - uses: actions/setup-python@v5
        with:
          python-version: "3.9"

      - name: Install pythonnet
        run: python -m pip install pythonnet==3.0.3

      - uses: compas-dev/compas-actions.ghpython_components@v5
        with:
          source: gh_components
          target: ghuser
          interpreter: cpython
          prefix: "CurveFold: "

      - uses: actions/upload-artifact@v4
        with:
          name: curvefold-ghuser
          path: ghuser
