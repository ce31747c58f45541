site_name: brachium
site_description: Musculoskeletal modelling of the human upper limb in Python
repo_name: brachium
docs_dir: docs
site_dir: site
use_directory_urls: false
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    primary: indigo
nav:
  - Home: index.md
  - Tutorials:
      - tutorials/index.md
      - tutorials/moment-arms-and-strength.md
      - tutorials/ejc-and-fitting.md
      - tutorials/seed001-load-sharing.md
      - tutorials/holzbaur-report.md
      - tutorials/forward-simulation.md
      - tutorials/ballistic-movement.md
      - tutorials/command-line.md
  - Guide:
      - guide.md
      - path-checks.md
      - compiled-code.md
      - opensim.md
  - Evidence:
      - validation.md
      - where-opensim-is-wrong.md
      - performance.md
  - Reference:
      - reference/api.md
      - reference/cli.md
      - reference/units.md
      - reference/osim-elements.md
      - reference/file-formats.md
      - inputs-and-errors.md
  - Project:
      - architecture.md
      - changelog.md
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            heading_level: 2
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
exclude_docs: |
  evidence.py
  hooks.py
