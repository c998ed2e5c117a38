"""``python -m ldlf``: the same command line as the ``ldlf`` console script."""

from ldlf.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
