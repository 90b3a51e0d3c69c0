"""The `roverbench` command line: main.py dispatches, one module per subcommand (cheap to import;
heavy imports run inside its handler), common.py the shared arguments."""
