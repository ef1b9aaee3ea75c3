site_name: polydactyl
site_description: The computational geometry of multi-finger robot grasping, certified.
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
exclude_docs: |
  hooks.py
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: false
            separate_signature: true
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - mkdocs-click
  - pymdownx.details
  - pymdownx.superfences
nav:
  - Home: index.md
  - User guide:
      - Decisions and certificates: guide.md
      - Objects: objects.md
      - Grip synthesis: synthesis.md
      - Quality and planning: quality.md
      - Independent regions: regions.md
      - Smooth objects: smooth.md
      - Finger gaits: gaits.md
      - Reactive grasping: reactive.md
      - Passive force closure: passive.md
      - Physics verification: physics.md
      - Grippers and hands: grippers.md
      - Kinematic hands: hands.md
      - Datasets: datasets.md
      - Figures and interactive pages: viewer.md
      - Performance: performance.md
  - Command line:
      - Overview and JSON: cli.md
      - Reference: cli-reference.md
  - API reference:
      - polydactyl: api/index.md
      - Decisions and wrenches: api/closure.md
      - Quality: api/quality.md
      - Objects: api/objects.md
      - Synthesis: api/synthesis.md
      - Regions and polytopes: api/regions.md
      - Reactive, gaits, passive: api/reactive.md
      - Physics, grippers, datasets: api/physics.md
      - Kinematic hands: api/hands.md
      - Figures and pages: api/viz.md
  - Gallery: gallery.md
  - Theory: theory.md
  - References: references.md
