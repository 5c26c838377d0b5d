{spacetime: {spin: -0.5}, camera: {model: distant, screen: 30, inclination: 85}, image: {width: 8, height: 4}}
