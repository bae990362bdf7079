# Build the book with the same script CI runs here (.ci/run: set-up, unit tests, nbval, the book
# build with -W, the PDF edition and the reproduction bundle, the browser check), then publish _build/html,
# which holds the PDF and the bundle beside the pages, to GitHub Pages from main.
# The job runs in Debian (bookworm): its Python is 3.11 and its chromium is the Debian package the
# browser check drives (Ubuntu's chromium is a snap). Linted by tests/test_workflow.py (actionlint).
name: book

on:
  push:
    branches: [main]
  pull_request:
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: pages-${{ github.ref }}
  cancel-in-progress: true

jobs:
  build:
    runs-on: ubuntu-latest
    container: debian:bookworm
    timeout-minutes: 60
    steps:
      - name: System packages (Python, npm, chromium, poppler-utils)
        run: |
          apt-get update -q
          DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            ca-certificates git python3 python3-venv python3-dev build-essential npm chromium poppler-utils
      - uses: actions/checkout@v5
      - name: Set up, test and build the book (.ci/run)
        run: bash .ci/run
      - name: Keep the built book
        uses: actions/upload-pages-artifact@v4
        with:
          path: _build/html

  deploy:
    needs: build
    if: github.event_name == 'push' && github.ref == 'refs/heads/main'
    runs-on: ubuntu-latest
    permissions:
      pages: write
      id-token: write
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - name: Publish to GitHub Pages
        id: deployment
        uses: actions/deploy-pages@v5
