from fastapi import APIRouter, Request
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse

from ..deps import CurrentUser
from ..security import docs_page_policy

router = APIRouter(include_in_schema=False)


@router.get("/api/openapi.json")
def openapi(request: Request, _user: CurrentUser) -> dict:
    return request.app.openapi()


@router.get("/api/docs", response_class=HTMLResponse)
def docs(_user: CurrentUser) -> HTMLResponse:
    page = get_swagger_ui_html(openapi_url="/api/openapi.json", title="wits API")
    page.headers["Content-Security-Policy"] = docs_page_policy(page.body)
    return page
