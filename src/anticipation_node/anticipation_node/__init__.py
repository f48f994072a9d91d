"""GP-LCRF human activity anticipation (thesis Ch. 6)."""
