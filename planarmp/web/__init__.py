"""`planarmp serve`: scenes, plans, grids and benchmark results in the browser, offline.

Needs the `web` extra (`pip install 'planarmp[web]'`: Starlette, uvicorn, plotly for its
bundled plotly.js)."""
