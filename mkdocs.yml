site_name: manipulability
site_description: Kinematic manipulability of constrained rigid multibody systems (Wen & Wilfinger)
repo_url: https://github.com/manipulability/manipulability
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
  - gallery:
      examples_dirs: examples
      gallery_dirs: docs/gallery
      filename_pattern: "/(planar|stewart|two_arms|three_finger|grasp_any)"
      within_subsection_order: FileNameSortKey
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
nav:
  - Home: index.md
  - Conventions: conventions.md
  - Theory: theory.md
  - Command line: cli.md
  - Builders:
      - Overview: builders/index.md
      - General multibody builder: builders/multibody.md
      - Serial chains: builders/chains.md
      - Contacts: builders/contacts.md
      - Planar 3-RPR platform: builders/planar_platform.md
      - Gough–Stewart platform: builders/stewart.md
      - Grasps (dedicated): builders/grasp.md
      - Grasp analyses of any system: builders/grasping.md
      - Model files: models.md
  - Importers:
      - Overview: importers.md
      - URDF: importers/urdf.md
      - MJCF (MuJoCo): importers/mjcf.md
      - Pinocchio: importers/pinocchio.md
  - Topics:
      - Grasps: grasps.md
      - Platforms: platforms.md
      - Sweeps: sweeps.md
      - Workspace, path and design studies: studies.md
      - Capacity polytopes: polytopes.md
      - Architecture: architecture.md
  - Gallery: gallery
  - API reference:
      - Analysis: api/analysis.md
      - Ellipsoid: api/ellipsoid.md
      - System: api/system.md
      - Reports and JSON: api/report.md
      - Plotting: api/plot.md
      - Registry and model files: api/models.md
      - Sweeps: api/sweep.md
      - Linear algebra and errors: api/linalg.md
