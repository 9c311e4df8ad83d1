name: types
obstacles:
  - name: a
    box: {size: big}
