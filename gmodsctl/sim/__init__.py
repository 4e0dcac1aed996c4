"""``gmodsctl sim``: an interactive trace simulator (the supervisor's console, §5.1)."""
