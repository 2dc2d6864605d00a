site_name: bento-gym
site_description: >-
  Simulated Bento Arm sensor streams, tile coding and selective Kanerva coding, and GVFs learned
  by true online TD(lambda).
docs_dir: docs
exclude_docs: |
  _ext/
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - User guide:
      - Install: guide/install.md
      - Quick start: guide/quickstart.md
      - A tour: guide/tour.md
      - Experiment configs: guide/configs.md
      - Replaying your own log: guide/own-log.md
      - Rendering and headless machines: guide/rendering.md
      - Examples: examples.md
  - Environments:
      - BentoArm/Sorting-v0: envs/sorting.md
      - BentoArm/Replay-v0: envs/replay.md
  - Design: design.md
  - Data formats: formats.md
  - Reproducibility across machines: reproducibility.md
  - API reference:
      - bento_gym: api/bento_gym.md
      - Experiment layer: api/experiment.md
      - representations: api/representations.md
      - agents: api/agents.md
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/_ext/rst_to_markdown.py:RstToMarkdown
            docstring_style: google
            filters: public
            members_order: source
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            show_if_no_docstring: true
            separate_signature: true
            merge_init_into_class: true
            heading_level: 2
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
