"""What the measurement scripts (scripts/measure_*.py) share, and the samplers' measurement:

  common.py         running paprsek (wall and CPU time per kind of run), its progress line,
                    log-log fits, the machine and the binary as the reports state them, and the
                    relative variance of one render estimated from two seeds;
  png.py            8-bit RGB PNGs read and written with the standard library, and image strips;
  samplers.py       the renders and comparisons of scripts/measure_samplers.py, section by section;
  samplers_doc.py   docs/measurements/sampling.md from those figures.

The scripts put scripts/ on the module path (Python does when a script in it is run), so this
package imports as `measure`."""
