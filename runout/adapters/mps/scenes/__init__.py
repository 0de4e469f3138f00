"""Embedded MPS scenes (``runout scenes`` lists them; ``runout simulate NAME`` runs one)."""
