"""``python -m cvtsize``."""
from .cli import entry

entry()
