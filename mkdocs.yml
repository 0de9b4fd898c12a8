# The docs site: `mkdocs build --strict` (tests/test_docs.py runs it in `make test`).
site_name: morphdev
site_description: Grow a robot's body while it learns to walk; a framework for morphological-development studies.
docs_dir: docs
theme:
  name: mkdocs
# The configuration and hook references are generated from the code while the site is built.
hooks:
  - docs/gen_reference.py
# Scripts beside the pages (this generator, figure scripts) are not part of the site.
exclude_docs: |
  *.py
markdown_extensions:
  - admonition
  - toc:
      permalink: true
validation:
  absolute_links: warn
  unrecognized_links: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Watching gaits: watching.md
  - Concepts: concepts.md
  - Reliability: reliability.md
  - Configuration: configuration.md
  - Writing plugins: plugins.md
  - The legged robots: morphology.md
  - Backends: backends.md
  - Learners: learners.md
  - Evaluators and speed: evaluators.md
  - The paper's study: paper.md
  - Reproducing the paper: study.md
  - On a cluster: cluster.md
  - The authors' setup: paper-setup.md
