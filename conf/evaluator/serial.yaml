# One simulator in the main process, one episode after another.
name: serial
workers: 1
