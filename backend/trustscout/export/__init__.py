"""The research archive: row generators per table, one CSV writer, a zip streamed to disk or HTTP.

``archive.write_archive`` and ``archive.archive_chunks`` build the same bytes for the CLI
and the console button.  Nothing here identifies a person: participants appear under their
study-local code, and recruitment ids are scrubbed from every free-text field.
"""
