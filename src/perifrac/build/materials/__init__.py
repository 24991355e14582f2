"""One factory per material of a case file's ``material.model``."""
