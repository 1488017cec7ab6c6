"""``python -m task2morph ARGS``: the ``task2morph`` command line (headless: no studio), run
through the Python module. A failure prints the CLI's one line and exits with 1."""

import sys

from . import Task2MorphError, cli


def main() -> int:
    """Runs ``sys.argv[1:]`` as a task2morph command line; returns the exit code."""
    try:
        cli(sys.argv[1:])
    except Task2MorphError as e:
        text = str(e)
        if text.lstrip().startswith(("Usage:", "task2morph")):  # --help / --version
            print(text, end="" if text.endswith("\n") else "\n")
            return 0
        print(f"error: {text}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
