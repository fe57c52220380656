# The quick checks of .ci/run, before each commit: `pip install pre-commit`, then
# `pre-commit install` once in the clone. ruff and mypy are the project's own, from the
# .venv the Quick start's test command makes (at the pinned versions of
# constraints.txt), so a hook and CI never disagree about a version or a setting.
#
# Not here, on purpose: ruff format (most of the code base is not in its style, and
# reformatting it would bury history) and an end-of-file fixer (some JSON documents,
# built-ins and defects among them, end without a newline as they were exported).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: mypy
        name: mypy
        entry: .venv/bin/mypy
        language: system
        types: [python]
        pass_filenames: false
      - id: trailing-whitespace
        name: trim trailing whitespace
        entry: trailing-whitespace-fixer
        language: python
        additional_dependencies: ["pre-commit-hooks==6.0.0"]
        types: [text]
        # The golden pictures are compared as written: never rewritten by a hook.
        exclude: ^tests/golden/references/
