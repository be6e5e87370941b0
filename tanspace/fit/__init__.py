"""``tanspace fit``: the cheapest core and format that draw a given scene within a budget.

budget.py reads the budget, pixels.py collects a scene's per-pixel vectors and measures a
format's error on them, space.py holds the formats searched and their cost, search.py
walks them cheapest first; the verb is tanspace.cli.fit."""
