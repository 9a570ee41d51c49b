# The documentation site: the pages of docs/ and an API reference generated from the
# docstrings. Build it with `mkdocs build --strict` (README; tests/test_docs_site.py).
site_name: flexjoint
site_description: Flexible-joint robot arms in constrained motion, on Pinocchio.
docs_dir: docs
site_dir: site
strict: true
# docs/hooks/ holds the build's own code, not pages
exclude_docs: |
  hooks/
# reports that generated figures come with, linked from the pages that show them
not_in_nav: |
  figures/
watch:
  - README.md
  - CHANGELOG.md
  - flexjoint

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.suggest

hooks:
  - docs/hooks/pages.py

extra_css:
  - stylesheets/extra.css

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight:
      use_pygments: true

plugins:
  - search
  - autorefs:
      resolve_closest: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            extensions:
              - docs/hooks/roles.py:SphinxRoles
            allow_inspection: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_object_full_path: false
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            show_signature_annotations: true
            signature_crossrefs: true
            merge_init_into_class: true
            docstring_section_style: table
            members_order: source
            group_by_category: true
            show_submodules: false

nav:
  - Home: index.md
  - Getting started:
      - Loading arms: arms_loading.md
      - Your own arm: your_own_arm.md
      - Section 4 results: results.md
  - The method:
      - Notation: notation.md
      - Equations in the code: equations.md
      - Errata: errata.md
      - The Section 4 scenario: scenario.md
      - Integrators: integrators.md
      - The IRIS arm: iris.md
      - Signals (A1): signals.md
  - Guides:
      - Gain design: gain_design.md
      - Task-space references: taskspace.md
      - Rigid joints: rigid_joints.md
      - Friction and torque limits: friction.md
      - Sensors: sensors.md
      - Estimation: estimation.md
      - Sweeps: sweeps.md
      - Scaling out: scaling.md
      - ROS 2: ros.md
      - A stage in the compiled kernel: native_stages.md
  - Reference:
      - Architecture: architecture.md
      - Reliability: reliability.md
      - Dependencies: dependencies.md
      - Every serial arm: arms.md
      - Changelog: changelog.md
  - API reference:
      - flexjoint: api/flexjoint.md
      - flexjoint.model: api/flexjoint.model.md
      - flexjoint.system: api/flexjoint.system.md
      - flexjoint.plant: api/flexjoint.plant.md
      - flexjoint.sensors: api/flexjoint.sensors.md
      - flexjoint.estimation: api/flexjoint.estimation.md
      - flexjoint.controllers: api/flexjoint.controllers.md
      - flexjoint.controllers.tuning: api/flexjoint.controllers.tuning.md
      - flexjoint.taskspace: api/flexjoint.taskspace.md
      - flexjoint.loop: api/flexjoint.loop.md
      - flexjoint.analysis: api/flexjoint.analysis.md
      - flexjoint.scenarios: api/flexjoint.scenarios.md
      - flexjoint.native: api/flexjoint.native.md
      - "Tools: flexjoint.cli": api/flexjoint.cli.md
      - "Tools: flexjoint.benchmarking": api/flexjoint.benchmarking.md
      - "Tools: flexjoint.viewer": api/flexjoint.viewer.md
      - "Tools: flexjoint.sweeps": api/flexjoint.sweeps.md
      - "Tools: flexjoint.ros": api/flexjoint.ros.md
