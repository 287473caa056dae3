site_name: ridgedyn
site_description: >-
  Finite element simulation of fingerprint-ridged skin sliding over textures: the quasi-static
  stick/slip cascade, explicit dynamics with exact Coulomb contact, and vibration spectra.
docs_dir: docs
strict: true
validation:
  omitted_files: warn  # docs/hooks.py puts every page into the nav, listed here or not
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - toc.follow

extra_css:
  - stylesheets/extra.css

hooks:
  - docs/hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

exclude_docs: |
  *.tmp
  hooks.py
  generated/

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Commands and outputs: guide/commands.md
      - Dynamic runs: guide/dynamic-runs.md
      - Spectra and the sensor: guide/spectra.md
      - Sweeps: guide/sweeps.md
      - Input validation: guide/input-validation.md
      - Configuration reference: guide/configuration.md
  - Theory and methods:
      - Quasi-static thesis cascade: theory/cascade.md
      - Event-driven cascade: theory/event-driven.md
      - Surface profiles: theory/surfaces.md
      - Explicit dynamics and kinematic contact: theory/explicit-dynamics.md
      - Energy accounting: theory/energy.md
      - Recording the signals: theory/sampling.md
      - Selective mass scaling: theory/mass-scaling.md
      - Reduced-order modal solver: theory/modal.md
      - Physical fingertip: theory/fingertip.md
  - The thesis reproduced: thesis.md
  - Verification:
      - What is checked: verification.md
  - Convergence studies: convergence.md
  - Studies: studies.md
  - Performance:  # pages that benchmarks/*.py --write-docs generate join this section (docs/hooks.py)
      - performance/index.md
  - API reference:
      - api/index.md
      - Foundation: api/foundation.md
      - FE core: api/fem.md
      - Physics: api/physics.md
      - Solvers: api/solvers.md
      - Results: api/results.md
      - Analysis: api/analysis.md
      - Applications: api/apps.md
      - Command line: api/cli.md
  - References: references.md
