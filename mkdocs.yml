site_name: pneu
site_description: Models, simulation and control of electro-pneumatic actuators ([Abry16], [Zheng16])
docs_dir: docs
site_dir: target/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Install: install.md
  - Python tour: tour.md
  - Command line: cli.md
  - Your actuator, step by step: workflow.md
  - Model reference:
      - "[Abry16] servo-pneumatic position and stiffness control": model/abry16.md
      - "[Abry16] on a single-rod cylinder": model/single_rod.md
      - "[Zheng16] variable-stiffness spring": model/zheng16.md
      - The simulated bench: model/simulator.md
      - Friction and stiction: model/friction.md
      - Valves from their datasheets: model/valves.md
      - Tubes between the valves and the cylinder: model/tubes.md
      - A supply that sags: model/supply.md
      - Beyond the papers: model/beyond.md
      - Errata and conventions: model/errata.md
  - File formats: files.md
  - Studies and batched benches: scale.md
  - "FMUs: in your own simulation": fmu.md
  - Firmware: firmware.md
  - Benchmarks: benchmarks.md
  - Extending pneu: extending.md
  - Python API: api.md
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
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
  anchors: warn
