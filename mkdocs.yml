site_name: synth
site_description: Design and analysis of fault-tolerant tendon-driven manipulators
repo_url: ""
docs_dir: docs
site_dir: site
strict: true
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
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
nav:
  - Home: index.md
  - Five-minute tour: tour.md
  - Manual:
      - "synth check": manual/check.md
      - MuJoCo models and workspaces: models.md
      - Fingertip forces after failures: forces.md
      - "synth patterns": manual/patterns.md
      - Realisability atlas: atlas.md
      - "synth bound": manual/bound.md
      - Routing topologies: topologies.md
      - "Tutorial: a gripper, a hand, MuJoCo": hand-tutorial.md
      - "synth solve": manual/solve.md
      - How solve finds the best design: solve-quality.md
      - "synth tensions": manual/tensions.md
      - "synth plot": manual/plot.md
      - "synth export": export.md
      - "Export: the fixed-tendon model": manual/export-fixed.md
      - Classification and sweeps on Dask: distributed.md
      - "Dask: where the time goes": distributed-speed.md
      - Design files: manual/design-files.md
      - Python API: manual/python-api.md
      - How results are verified: manual/verification.md
      - Limits and guarantees: limits.md
      - What synth found beyond the paper: manual/findings.md
  - Architecture: architecture.md
  - Dependencies: dependencies.md
  - API reference: reference.md
