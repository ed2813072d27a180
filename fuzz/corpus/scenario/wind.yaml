name: wind
duration: 20
vehicle: {lift: horizontal, c_lift: 0.01}
wind: {mean: [3, 0, 0], turbulence: moderate, gust: {amplitude: 2, direction: [0, 1, 0], start: 5, length: 2}}
