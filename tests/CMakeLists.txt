# Cross-area tests live beside their areas (lib/supertwist/*/test). This folder holds the
# shared test support and the whole-product tests (install/consumer, CLI, integration).
