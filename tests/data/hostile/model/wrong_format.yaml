format: tasknet-net/1
places: {}
