"""RAPID for the ABB IRB 1600: a checked plan written as an offline program, and read back to re-check.

- ``writer``: ``write_rapid(plan, "FILE.mod")`` and ``rapid_program``: every target solved and
  checked first (``robot_model``), then the modules' text (``render``), written whole or not at all;
- ``checker``: ``check_rapid("FILE.mod")`` re-reads a program (``reader``, ``data``) and checks it
  again: RAPID syntax (``rapidchecker`` and this package's rules), references, numbers, speeds,
  reach and joint limits (``reach``) in each robtarget's ``robconf`` (``robconf``);
- ``syntax``: identifiers, numbers and file names shared by both sides.

Speeds are the plan's feeds: each move runs at its target frame's feed rounded down to 0.1 mm/s, one
``speeddata`` per distinct value; air moves at ``RapidSettings.air_speed_mm_s``. The tool-speed
limit, 250 mm/s by default (ISO 10218-1's reduced speed), is this project's assumption, not ABB's.
"""
