site_name: ldlf
site_description: LTLf/LDLf on finite traces compiled to minimal DFAs, and the RL tooling that consumes them
repo_name: ldlf
docs_dir: docs
strict: true
hooks:
  - mkdocs_hooks.py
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
  - pymdownx.highlight
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            extensions:
              - mkdocs_hooks.py:ExampleSections
            show_source: false
            members_order: source
            show_root_heading: true
            heading_level: 2
            filters: ["!^_"]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Writing specifications: specifications.md
  - The compiler: compiler.md
  - Your own environment: environments.md
  - Training: training.md
  - Integrations: integrations.md
  - Options, GVFs, termination critic: options.md
  - Results: results.md
  - Historical figures: historical.md
  - Design: design.md
  - API reference:
      - ldlf: api/ldlf.md
      - ldlf.automata: api/automata.md
      - ldlf.rl (product MDP): api/rl.md
      - ldlf.rl.envs: api/envs.md
      - ldlf.rl.agents: api/agents.md
      - ldlf.rl.training: api/training.md
      - ldlf.rl.integrations: api/integrations.md
  - Changelog: changelog.md
