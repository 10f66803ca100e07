"""The runners of the ``specdyn`` commands, one module a command: each turns the parsed
arguments (`specdyn.cli.build_parser`) into calls of the library and its results into files
and lines of output, and returns the exit code. They import the library and `specdyn.io`;
nothing below them imports them (`specdyn.cli` does the parsing and reports the errors).
"""
