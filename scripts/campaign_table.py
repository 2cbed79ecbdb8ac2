"""Reading a campaign's episodes.csv for the breakdown scripts (campaign_reach.py,
campaign_restitution.py): the rows, or exit status 2 with one line naming what is wrong."""
import csv
import sys


def read_rows(path: str, column: str, prog: str) -> list:
    """The table's rows; exits 2 if the file cannot be read or lacks `column`."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        sys.exit(2)
    if not rows or column not in rows[0]:
        print(f"{prog}: {path}: no {column} column (not a campaign table, or one written before "
              "the column existed?)", file=sys.stderr)
        sys.exit(2)
    return rows
