# The documentation site: `mkdocs build --strict` (CI) or `mkdocs serve` to read it locally.
# Every console session in these pages is re-run by tests/test_docs.py.
site_name: fsmcheck
site_description: A model checker and trace explorer for finite-state machines
docs_dir: docs
site_dir: build/site
exclude_docs: |
  *.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Tours:
      - Checking and running machines: checking.md
      - Pictures: pictures.md
      - Systems (Exercise 5): systems.md
      - Statecharts: statecharts.md
      - Refinement: refinement.md
      - Temporal logic: temporal.md
      - Symbolic engines: symbolic.md
      - Choosing an engine (BDDs): engines.md
      - The trace explorer: explorer.md
      - Imports, exports, CI, pytest: ecosystem.md
      - Implementations, tests, learning: implementations.md
      - Hybrid automata (Exercise 7): hybrid.md
      - Performance: performance.md
      - Parallel and distributed search: parallel.md
  - Reference:
      - The .fsm language: language.md
      - Command-line conventions: cli.md
      - Exit codes and JSON: exit-codes.md
      - Python API: api.md
  - Reports:
      - KISS2 corpus: kiss2-report.md
      - DOT corpus: dot-report.md
      - SCXML corpus: scxml-report.md
  - Development: development.md
