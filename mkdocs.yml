# The docs site: `mkdocs build --strict` (tests/test_docs.py runs it in `make test`).
site_name: morphdev
site_description: Grow a robot's body while it learns to walk; a framework for morphological-development studies.
docs_dir: docs
theme:
  name: mkdocs
# The reference pages (docs/reference/configuration.md, hooks.md, body.md) are committed
# Markdown written by docs/gen_reference.py; reference/api.md is rendered by mkdocstrings.
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            members_order: source
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            extensions:
              # Sphinx roles (:class:`~a.B`) in the docstrings become code, as on the generated pages.
              - docs/griffe_roles.py:Roles
# Scripts beside the pages (the generator, figure scripts) are not part of the site.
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
  - "Trackers: TensorBoard, MLflow": trackers.md
  - Concepts: concepts.md
  - Development: development.md
  - Reliability: reliability.md
  - Configuration: configuration.md
  - Writing plugins: plugins.md
  - Reference:
      - Configuration keys: reference/configuration.md
      - Hooks and interfaces: reference/hooks.md
      - "The body: Body, Link, Joint": reference/body.md
      - Python API: reference/api.md
  - The legged robots: morphology.md
  - Backends: backends.md
  - Learners: learners.md
  - "Quality diversity: MAP-Elites": quality-diversity.md
  - Evaluators and speed: evaluators.md
  - The paper's study: paper.md
  - Reproducing the paper: study.md
  - "The analysis; every individual: lineages, networks, species": analysis.md
  - The study's run log: study-log.md
  - On a cluster: cluster.md
  - The authors' setup: paper-setup.md
