"""The oTree side of ``bench.versus_otree``: its pinned install and the app it serves.

The app is the smallest oTree study equivalent to a TrustScout mission: one player, ten
rounds, each a choice page (the robot's recommendation, a radio choice "gear" / "no gear")
and a results page (was the robot right, was the player hurt, the points so far). It is
written as oTree 6 expects a project: ``settings.py`` with ``SESSION_CONFIGS``, one app
folder in the single-file ``__init__.py`` format with its page templates.  ``otree
prodserver`` serves it from ``db.sqlite3`` in the project folder (the SQLite oTree uses when
no ``DATABASE_URL`` is set).

oTree is installed with pip from the package registry into its own virtual environment
(``var/otree-venv``), pinned, and reused when it is already there: it brings old pins of
Starlette, SQLAlchemy and uvicorn that must not meet TrustScout's.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlsplit

import httpx

from trustscout.sim.server import LocalServer, ServerError

OTREE_VERSION = "6.0.15"
APP = "scout"  # the app's folder and NAME_IN_URL
CONFIG = "scout"  # the session config's name
ROUNDS = 10
CHOICE_PAGE, RESULTS_PAGE = "Choice", "Results"
ADMIN_PASSWORD = "bench-versus"
REST_KEY = "bench-versus-rest-key"

SETTINGS = f'''\
from os import environ

SESSION_CONFIGS = [
    dict(name={CONFIG!r}, display_name="Scouting with a robot (bench)", app_sequence=[{APP!r}],
         num_demo_participants=1),
]
SESSION_CONFIG_DEFAULTS = dict(real_world_currency_per_point=1.00, participation_fee=0.00, doc="")
PARTICIPANT_FIELDS = []
SESSION_FIELDS = []
LANGUAGE_CODE = "en"
REAL_WORLD_CURRENCY_CODE = "USD"
USE_POINTS = True
ADMIN_USERNAME = "admin"
ADMIN_PASSWORD = environ.get("OTREE_ADMIN_PASSWORD")
DEMO_PAGE_INTRO_HTML = ""
SECRET_KEY = "bench-versus-not-a-secret"
'''

INIT = f'''\
import random

from otree.api import *

doc = """One player, {ROUNDS} rounds: the robot recommends, the player chooses, the result shows."""


class C(BaseConstants):
    NAME_IN_URL = {APP!r}
    PLAYERS_PER_GROUP = None
    NUM_ROUNDS = {ROUNDS}
    GEAR_MINUTES = 3
    INJURY_MINUTES = 4


class Subsession(BaseSubsession):
    pass


class Group(BaseGroup):
    pass


class Player(BasePlayer):
    threat = models.BooleanField()
    recommendation = models.StringField()
    choice = models.StringField(
        choices=[["gear", "Put on protective gear"], ["no_gear", "Go in without gear"]],
        widget=widgets.RadioSelect,
        label="What do you do?",
    )
    injured = models.BooleanField(initial=False)
    minutes = models.IntegerField(initial=0)


def creating_session(subsession: Subsession):
    for p in subsession.get_players():
        rng = random.Random(f"{{p.participant.code}}:{{subsession.round_number}}")
        p.threat = rng.random() < 0.4
        right = rng.random() < 0.8
        p.recommendation = "gear" if p.threat == right else "no_gear"


class {CHOICE_PAGE}(Page):
    form_model = "player"
    form_fields = ["choice"]

    @staticmethod
    def before_next_page(player: Player, timeout_happened):
        gear = player.choice == "gear"
        player.injured = player.threat and not gear
        player.minutes = (C.GEAR_MINUTES if gear else 0) + (C.INJURY_MINUTES if player.injured else 0)
        player.payoff = 10 - player.minutes


class {RESULTS_PAGE}(Page):
    @staticmethod
    def vars_for_template(player: Player):
        return dict(
            robot_right=(player.recommendation == "gear") == player.threat,
            total=sum(p.payoff for p in player.in_all_rounds()),
        )


page_sequence = [{CHOICE_PAGE}, {RESULTS_PAGE}]
'''

CHOICE_HTML = """\
{{ block title }}Building {{ player.round_number }} of {{ C.NUM_ROUNDS }}{{ endblock }}
{{ block content }}
    <p>The robot has scouted the building. It recommends:
       <strong>{{ if player.recommendation == "gear" }}put on protective gear{{ else }}no gear needed{{ endif }}</strong>.</p>
    {{ formfields }}
    {{ next_button }}
{{ endblock }}
"""

RESULTS_HTML = """\
{{ block title }}Result{{ endblock }}
{{ block content }}
    <p>The robot was {{ if robot_right }}right{{ else }}wrong{{ endif }}.
       {{ if player.injured }}You were injured.{{ else }}You were not injured.{{ endif }}
       This building took {{ player.minutes }} minutes; your points so far: {{ total }}.</p>
    {{ next_button }}
{{ endblock }}
"""


def project_files() -> dict[str, str]:
    """Relative path → text of every file of the generated oTree project."""
    return {
        "settings.py": SETTINGS,
        "requirements.txt": f"otree=={OTREE_VERSION}\n",
        f"{APP}/__init__.py": INIT,
        f"{APP}/{CHOICE_PAGE}.html": CHOICE_HTML,
        f"{APP}/{RESULTS_PAGE}.html": RESULTS_HTML,
        "_static/global/empty.css": "",
    }


def write_project(dest: Path) -> Path:
    """Write the project into ``dest`` (replacing earlier files, keeping nothing else)."""
    dest.mkdir(parents=True, exist_ok=True)
    for rel, text in project_files().items():
        path = dest / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return dest


def ensure_otree(venv: Path) -> Path:
    """The ``otree`` command of a venv holding oTree ``OTREE_VERSION``, installed if missing."""
    exe = venv / "bin" / "otree"
    python = venv / "bin" / "python"
    if exe.exists() and _installed_version(python) == OTREE_VERSION:
        return exe
    print(f"installing oTree {OTREE_VERSION} into {venv} (once)", file=sys.stderr)
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(python), "-m", "pip", "install", "-q", f"otree=={OTREE_VERSION}"], check=True)
    return exe


def _installed_version(python: Path) -> str:
    done = subprocess.run([str(python), "-c", "import otree; print(otree.__version__)"],
                          capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else ""


class OTreeServer(LocalServer):
    """``otree prodserver`` on a free loopback port, run in the generated project's folder."""

    def __init__(self, otree: Path, project: Path, log: Path | None = None, startup_timeout: float = 60.0) -> None:
        super().__init__(f"sqlite:///{project / 'db.sqlite3'}", log=log, startup_timeout=startup_timeout)
        self.otree, self.project = otree, project

    def command(self) -> list[str]:
        return [str(self.otree), "prodserver", f"127.0.0.1:{self.port}"]

    def start(self) -> OTreeServer:
        # prodserver starts ``otree timeoutsubprocess`` by name: its venv's bin goes first on PATH.
        env = {**os.environ, "PATH": f"{self.otree.parent}{os.pathsep}{os.environ.get('PATH', '')}",
               "OTREE_PRODUCTION": "1", "OTREE_AUTH_LEVEL": "STUDY",
               "OTREE_ADMIN_PASSWORD": ADMIN_PASSWORD, "OTREE_REST_KEY": REST_KEY}
        for name in ("DATABASE_URL", "VIRTUAL_ENV", "PYTHONPATH"):
            env.pop(name, None)  # oTree's SQLite file, and none of TrustScout's environment
        out = open(self.log, "ab") if self.log else subprocess.DEVNULL  # noqa: SIM115
        self.proc = subprocess.Popen(self.command(), cwd=self.project, env=env, stdout=out,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + self.startup_timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise ServerError(f"otree prodserver exited with status {self.proc.returncode} while starting")
            try:
                if httpx.get(f"{self.url}/api/otree_version", headers=_REST, timeout=1.0).status_code == 200:
                    return self
            except httpx.TransportError:
                pass
            time.sleep(0.2)
        raise ServerError(f"otree prodserver did not answer on {self.url} within {self.startup_timeout:g} s")

    def create_session(self, participants: int) -> str:
        """A new session of the study for ``participants``; its session-wide link's path."""
        resp = httpx.post(f"{self.url}/api/sessions", headers=_REST, timeout=600.0,
                          json={"session_config_name": CONFIG, "num_participants": participants})
        resp.raise_for_status()
        return urlsplit(resp.json()["session_wide_url"]).path


_REST = {"otree-rest-key": REST_KEY}
