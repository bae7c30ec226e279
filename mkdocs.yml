# The documentation site: `make docs` writes the generated pages (python -m trackslip_gen.docs)
# and builds it in strict mode into build/site/ (a broken link or a missing page fails).
site_name: trackslip-gen
site_description: The paper's derivation checked, its controller generated as C and Python, and run
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
hooks:
  - trackslip_gen/docs/mkdocs_hook.py
markdown_extensions:
  - admonition
  - pymdownx.details
  - pymdownx.superfences
  - tables
  - toc:
      permalink: true
      # GitHub's slugs (unicode kept): the generated reports link their own headings so
      slugify: !!python/object/apply:pymdownx.slugs.slugify {kwds: {case: lower}}
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Overview: index.md
  - Tutorial: tutorial.md
  - Guide:
      - The derivation: derivation.md
      - Generated code: generated-code.md
      - Simulation: simulation.md
      - Software in the loop: sil.md
      - Without a velocity sensor: estimator-loop.md
      - On a physics plant (MuJoCo): mujoco.md
      - Campaigns: campaigns.md
      - On a microcontroller: mcu.md
      - Layout of the repository: layout.md
  - Reference:
      - Command line: reference/cli.md
      - Scenario keys: reference/scenario-keys.md
      - Generated functions: reference/functions.md
      - "C API: laws and error codes": reference/error-codes.md
      - "Who passes what": reference/contract.md
      - "make targets": reference/make-targets.md
      - Modules: reference/modules.md
  - Reports:
      - Derivation audit: generated/derivation/report.md
      - Section 4 reproduced: generated/report/README.md
  - Certification:
      - What is certified: certification.md
      - MISRA C:2012 compliance: generated/misra/compliance.md
      - Run-time errors proven absent (Eva): generated/proof/README.md
  - Benchmarks:
      - benchmarks/index.md
      - Controller calls: benchmarks/controller-calls.md
      - Sampled loop: benchmarks/sampling.md
      - Slip estimator loop: benchmarks/estimation.md
      - Skid EKF on MuJoCo: benchmarks/skid-identification.md
      - Estimator kernels on the M4F: benchmarks/estimator-cost.md
      - Microcontroller cost: benchmarks/mcu.md
      - Campaigns against diffrax: benchmarks/sweep.md
      - MuJoCo plant study: plant-study/README.md
