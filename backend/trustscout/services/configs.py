"""Parsed study configs, cached per content hash: ``study.versions`` under the services' name.

The cache lives in ``study`` so that ``export`` (below the services) reads it too.
"""

from trustscout.study.versions import cached as cached
from trustscout.study.versions import config_for as config_for
