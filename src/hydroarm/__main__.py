"""``python -m hydroarm``: the command line (see hydroarm.cli)."""

from hydroarm.cli import main

if __name__ == "__main__":
    main()
