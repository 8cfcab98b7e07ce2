"""Services: the transaction owners between the HTTP/CLI edges and the store.

Each public function opens one transaction (``db.write()`` / ``db.read()``), so a request
either happens completely or not at all.
"""
