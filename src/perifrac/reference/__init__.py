"""Independent references: closed forms (and, later, FEM)."""
