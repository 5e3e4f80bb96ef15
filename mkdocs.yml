site_name: regen-suspension
site_description: Full-vehicle model of electromagnetic energy-harvesting suspensions
repo_name: regen-suspension
docs_dir: docs
site_dir: site
strict: true
# The build hook is code, not a page.
exclude_docs: |
  hooks/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - search.highlight
    - content.code.copy

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

hooks:
  # One page per CLI command from its argparse definition; one API page per public
  # subpackage from its __all__ (so neither --help nor __all__ can disagree with the site).
  - docs/hooks/generated_pages.py

plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorials/*.ipynb"]
      execute: true
      allow_errors: false
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/hooks/sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 2
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]

validation:
  nav:
    omitted_files: info
  links:
    not_found: warn
    anchors: info
    unrecognized_links: info

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Reproducing the paper: paper.md
  - The vehicle file:
      - The file format: vehicle-file.md
      - Real suspension hardware: hardware.md
  - The model and its derivation:
      - The model: model.md
      - The paper's model, restated: model-restatement.md
      - Generated code: generated-code.md
  - Linear analyses: harvester.md
  - The full vehicle: nonlinear.md
  - Time histories: time-domain.md
  - Random roads and comfort: random-road.md
  - Driving a cycle: drive.md
  - Control: semi-active.md
  - Design:
      - Sweeps: sweeps.md
      - Optimisation: optimize.md
  - Interoperability:
      - FMU, OpenCRG, C: interoperability.md
      - Roads, OpenCRG and spectra: roads.md
  - Tutorials:
      - Modes, Bode plots, energy ledger: tutorials/01-modes-bode-energy.ipynb
      - Harvesting versus comfort: tutorials/02-random-road-tradeoff.ipynb
      - The full vehicle on a bump: tutorials/03-full-vehicle-bump.ipynb
      - Designing a rotary harvester: tutorials/04-rotary-harvester.ipynb
      - Regenerative semi-active control: tutorials/05-semi-active.ipynb
      - FMU export with FMPy: tutorials/06-fmu-fmpy.ipynb
  - Command line:
      - Overview: cli/index.md
      - The command line: cli.md
      - Walk-throughs: commands.md
  - Architecture:
      - The layout and its layers: architecture.md
      - The test suite: testing.md
  - Performance: performance.md
  - API reference:
      - Overview: api/index.md
  - Changelog: changelog.md
