This is not a model at all, but a long line of prose that goes on and on.
