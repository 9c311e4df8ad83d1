name: nothing
sampling: {subdivisions: 10}
