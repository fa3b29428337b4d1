site_name: vs-lines
site_description: Visual servoing from lines (Andreff, Espiau & Horaud) in a simulated MuJoCo welding cell.
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            show_source: false
            show_root_heading: true
            members_order: source
            docstring_style: google
            show_if_no_docstring: true
            filters: ["!^_"]
nav:
  - Home: index.md
  - Getting started:
      - Command line: cli.md
      - Scenarios: scenarios.md
      - Scenario keys: scenario-keys.md
      - Python API: python.md
  - The law and the paper:
      - The law and the paper: law.md
      - Reproducing the paper: paper.md
      - Results table: figures/results.md
  - Your own cell:
      - Arm, calibration, part, frames: cell.md
      - Realism: realism.md
      - Render stages: render-stages.md
      - Welding the seams: welding.md
  - Studies:
      - Comparing control laws: comparison.md
      - Comparison report: comparison/report.md
      - Visibility law: comparison/visibility-law.md
      - Region of attraction: comparison/region-of-attraction.md
      - Stated accuracy: accuracy.md
      - Accuracy coverage: accuracy/coverage.md
  - Recordings: recordings.md
  - Plants: plants.md
  - Reliability: reliability.md
  - Architecture: architecture.md
  - Development: development.md
  - API reference:
      - reference/index.md
      - The flat API: reference/api.md
      - Geometry: reference/geometry.md
      - Control: reference/control.md
      - Loop and runner: reference/loop.md
      - Scenarios: reference/config.md
      - Vision: reference/vision.md
      - Kinematic plant: reference/kinematic.md
      - The MuJoCo cell: reference/cell.md
      - Robot: reference/robot.md
      - Models: reference/model.md
      - Plants: reference/plants.md
      - Studies: reference/studies.md
      - Files and progress: reference/io.md
      - Recordings: reference/record.md
      - Errors: reference/errors.md
