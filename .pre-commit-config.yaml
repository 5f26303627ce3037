# `pip install pre-commit && pre-commit install`: the checks CI runs, before every commit.
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8
    hooks:
      - id: ruff
      - id: ruff-format
  - repo: local
    hooks:
      - id: import-linter
        name: layer contracts (import-linter)
        entry: lint-imports
        language: system
        pass_filenames: false
        types: [python]
