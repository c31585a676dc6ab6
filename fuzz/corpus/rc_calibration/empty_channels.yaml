channels: {}
