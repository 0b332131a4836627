"""The jobs that run a graph or talk to one: the experiment (launch, run, record), the manual command
tool, and the calibrate command's inputs. They import the nodes and the plumbing."""
