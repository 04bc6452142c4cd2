"""Paths of the checkout that the tests read (the README, docs, config, launch files)."""

import os

#: The checkout's root: the folder with package.xml and setup.py.
PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
