name: nothing
transitions: {}
