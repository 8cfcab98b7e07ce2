"""A researcher clicking through the console: every same-origin GET link under ``/console``
reachable from ``/console``, read with the standard library's ``html.parser``.

What counts as a link: ``<a href>``, ``<img src>`` and GET forms (a GET form is a link
with a query; it is submitted once as it stands and once with every checkbox ticked, so
"include simulated" pages are opened too).  POST forms change state and are never
submitted; logout and login are never followed.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from html.parser import HTMLParser
from urllib.parse import urlencode, urljoin, urlsplit, urlunsplit

import httpx

SKIP = ("/console/logout", "/console/login")


@dataclass
class _Form:
    action: str
    fields: list[tuple[str, str]] = field(default_factory=list)
    checkboxes: list[tuple[str, str]] = field(default_factory=list)
    select: str | None = None
    options: list[tuple[str, bool]] = field(default_factory=list)


class LinkParser(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.links: list[str] = []
        self.forms: list[_Form] = []
        self._form: _Form | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        if tag == "a" and "href" in a:
            self.links.append(a["href"])
        elif tag == "img" and "src" in a:
            self.links.append(a["src"])
        elif tag == "form":
            get = a.get("method", "get").lower() == "get"
            self._form = _Form(a.get("action", "")) if get else None
        elif self._form is not None and tag == "input" and a.get("name"):
            kind = a.get("type", "text").lower()
            if kind == "checkbox":
                self._form.checkboxes.append((a["name"], a.get("value") or "on"))
                if "checked" in a:
                    self._form.fields.append((a["name"], a.get("value") or "on"))
            elif kind not in ("submit", "button", "file", "radio"):
                self._form.fields.append((a["name"], a.get("value", "")))
        elif self._form is not None and tag == "select":
            self._form.select, self._form.options = a.get("name"), []
        elif self._form is not None and tag == "option" and self._form.select is not None:
            self._form.options.append((a.get("value", ""), "selected" in a))

    def handle_endtag(self, tag: str) -> None:
        if tag == "select" and self._form is not None and self._form.select is not None:
            chosen = [v for v, sel in self._form.options if sel] or [v for v, _ in self._form.options[:1]]
            self._form.fields += [(self._form.select, v) for v in chosen]
            self._form.select = None
        elif tag == "form" and self._form is not None:
            self.forms.append(self._form)
            self._form = None

    def targets(self, page: str) -> list[str]:
        out = [urljoin(page, href) for href in self.links]
        for f in self.forms:
            action = urljoin(page, f.action) if f.action else page.split("?")[0]
            ticked = f.fields + [c for c in f.checkboxes if c not in f.fields]
            for fields in (f.fields, ticked):
                out.append(f"{action}?{urlencode(fields)}" if fields else action)
        return out


@dataclass(frozen=True)
class Visit:
    url: str
    status: int
    content_type: str
    body: str
    referrer: str


def crawl(client: httpx.Client, start: str = "/console", limit: int = 500) -> dict[str, Visit]:
    """Breadth-first over the console from ``start``; every page fetched once (by path and
    query).  Stops with an error beyond ``limit`` pages, so a link loop cannot run on."""
    base = urlsplit(str(client.base_url))
    origin = (base.scheme, base.netloc)
    seen: dict[str, Visit] = {}
    queue: deque[tuple[str, str]] = deque([(urljoin(str(client.base_url), start), "")])
    queued = {queue[0][0]}
    while queue:
        url, referrer = queue.popleft()
        if len(seen) >= limit:
            raise AssertionError(f"more than {limit} console pages: the crawl is not bounded")
        try:
            r = client.get(url, follow_redirects=False)
        except httpx.TransportError as exc:  # the server dropped the connection mid-answer
            seen[url] = Visit(url, 0, "", f"{type(exc).__name__}: {exc}", referrer)
            continue
        ctype = r.headers.get("content-type", "")
        text = r.text if ctype.startswith(("text/", "image/svg")) else ""
        seen[url] = Visit(url, r.status_code, ctype, text, referrer)
        if not ctype.startswith("text/html"):
            continue
        parser = LinkParser()
        parser.feed(text)
        for target in parser.targets(url):
            parts = urlsplit(target)
            if (parts.scheme, parts.netloc) != origin or not parts.path.startswith("/console"):
                continue
            if parts.path.rstrip("/") in SKIP:
                continue
            clean = urlunsplit((parts.scheme, parts.netloc, parts.path, parts.query, ""))
            if clean not in queued:
                queued.add(clean)
                queue.append((clean, url))
    return seen
