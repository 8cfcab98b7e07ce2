"""Page routes: the server-rendered shells the browser loads (participant pages)."""
