# A scenario whose format line was left out: the tools would read it as a net.
name: forgotten
models: [missing.yaml]
base: M
