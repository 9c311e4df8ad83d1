name: empty
obstacles: []
