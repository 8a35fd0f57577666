"""Cross-checks against Siconos 4.4 (Debian's python3-siconos, run by /usr/bin/python3): :mod:`.siconos`."""
