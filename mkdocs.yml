# The documentation site: `mkdocs serve` (live preview) or `mkdocs build --strict --site-dir DIR`
# (what .ci/run does), with the `docs` extra installed (`pip install -e ".[docs]"`).
site_name: cloth-servo-suite
site_description: >-
  Vision-based cloth manipulation in MuJoCo: Gymnasium and dm_control envs, the HOW
  visual-feedback-dictionary controller, baselines and benchmarks.
docs_dir: docs
strict: true
# Wide tables scroll sideways, denser cells, a wider grid (tests/test_docs_html.py checks the site).
extra_css:
  - stylesheets/extra.css

theme:
  name: material
  features:
    - navigation.tabs
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - search.suggest
    - search.highlight
    - content.code.copy
    - toc.follow
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode

# docs/hooks/repo_links.py: the pages keep the repository-relative links that work on GitHub
# (../README.md, ../benchmarks/results/*.png); the hook maps them into the site.
# docs/hooks/env_reference.py: writes reference/tasks.md (every task's keywords and info keys)
# from the code and fails the build when a keyword has no description in its class's docstring.
# docs/hooks/settings_reference.py: writes reference/settings.md from how_policy.settings and cloth_eval.settings.
hooks:
  - docs/hooks/repo_links.py
  - docs/hooks/env_reference.py
  - docs/hooks/settings_reference.py

exclude_docs: |
  hooks/

nav:
  - Home: index.md
  - User guide:
      - Environments: environments.md
      - Observation modes: observations.md
      - The controller: controller.md
      - Servo settings: settings.md
      - Dictionaries: dictionaries.md
      - Evaluation and RL: evaluation.md
      - Add a task: add_task.md
      - Fit a servo: fit.md
  - Results:
      - Results: results.md
      - Benchmarks: benchmarks.md
  - API reference:
      - Task keywords: reference/tasks.md
      - Settings: reference/settings.md
      - Environments: reference/environments.md
      - Controller: reference/controller.md
      - Evaluation: reference/evaluation.md
      - Sweeps: reference/sweeps.md
  - Project:
      - Layout: layout.md

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # scripts/ and benchmarks/ are not installed; the repository root finds every package.
          paths: [.]
          options:
            # Sphinx roles (:class:`x`) as links (docs/hooks/sphinx_roles.py).
            extensions:
              - docs/hooks/sphinx_roles.py:SphinxRoles
            # The code's docstrings use ':param x:' fields (Sphinx); how_policy.policy's use numpy
            # sections and its block sets docstring_style: numpy (reference/controller.md).
            docstring_style: sphinx
            docstring_section_style: list
            show_source: false
            members_order: source
            merge_init_into_class: true
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            filters: ["!^_"]
            heading_level: 2
