site_name: ldlf
site_description: LTLf/LDLf on finite traces compiled to minimal DFAs, and the RL tooling that consumes them
repo_name: ldlf
docs_dir: docs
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
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            members_order: source
            show_root_heading: true
            heading_level: 2
            filters: ["!^_"]
nav:
  - Home: index.md
  - API reference:
      - ldlf: api/ldlf.md
      - ldlf.automata: api/automata.md
      - ldlf.rl: api/rl.md
